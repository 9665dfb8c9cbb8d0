"""Whether bf16 autocast pays on this CPU, from the flags of /proc/cpuinfo."""

from twin.train.cpu import amp_advice, cpu_flags, cpu_has_bf16

XEON_AVX512 = """processor\t: 0
model name\t: Intel(R) Xeon(R) Processor @ 2.00GHz
flags\t\t: fpu sse2 avx avx2 avx512f avx512bw avx512_vnni
"""
SAPPHIRE_RAPIDS = XEON_AVX512.replace("avx512_vnni", "avx512_vnni avx512_bf16 amx_bf16 amx_tile")
ARM = "processor\t: 0\nFeatures\t: fp asimd evtstrm\n"


def test_flags_are_read_from_the_flags_lines():
    assert cpu_flags(XEON_AVX512) == {"fpu", "sse2", "avx", "avx2", "avx512f", "avx512bw",
                                      "avx512_vnni"}
    assert cpu_flags(ARM) == set()


def test_bf16_instructions_are_told_apart():
    assert cpu_has_bf16(XEON_AVX512) is False
    assert cpu_has_bf16(SAPPHIRE_RAPIDS) is True
    assert cpu_has_bf16(ARM) is None  # no x86 flags: unknown


def test_amp_is_advised_against_only_on_a_cpu_known_to_lack_bf16():
    advice = amp_advice("cpu", XEON_AVX512)
    assert advice is not None and "--amp" in advice and "amx_bf16" in advice
    assert amp_advice("cpu", SAPPHIRE_RAPIDS) is None
    assert amp_advice("cpu", ARM) is None
    assert amp_advice("cuda", XEON_AVX512) is None
