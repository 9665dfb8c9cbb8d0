"""The kinematics package stands on its own floor: it loads no scenes, robot or datagen module."""

import subprocess
import sys


def test_twin_kinematics_imports_no_higher_floor():
    code = (
        "import sys\n"
        "import twin.kinematics.camera_rig, twin.kinematics.errors, twin.kinematics.hand\n"
        "import twin.kinematics.ik, twin.kinematics.model, twin.kinematics.views\n"
        "higher = ('twin.scenes', 'twin.robot', 'twin.datagen', 'twin.perception', 'twin.train')\n"
        "print(sorted(m for m in sys.modules if m.startswith(higher)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
