"""Joint paths for a step's chain of lines: choosing an arm configuration that follows them all.

With the hand pointing down, the Panda reaches the board's near ranks (0.23 m from its base) only
with its wrist bent back beyond the TCP, and the far ranks only with the wrist in front of it; the
two kinds of configuration are not connected within the joint limits, and at the approach height
the near ranks are at the edge of the arm's reach. A step's lines are therefore solved in one
go, by warm-started IK (:func:`twin.robot.cartesian.solve_line`), from a start configuration
chosen among candidates: IK of the chain's first point (or of the bottom of its first descent,
solved upwards) from each seed of :data:`SEEDS`, at each of the four hand yaws along the board's
diagonals (the fingers are symmetric, so the two diagonals, each in both senses, grip alike),
nearest to the arm's current configuration first. A line that comes back up the one just come
down reuses its path. When no candidate follows the whole chain, it is split where the piece is
in the air (at a fraction of the carry line) and the arm reconfigures there, holding the piece,
with a joint-space move (:class:`Reconfigure`); a slide that no configuration follows is carried
as a hop instead (the caller builds that chain).

Several plans may follow a chain; a ``penalty`` (the caller's kinematic collision check) picks
the first without collisions, trying each plan also with approach and retreat lines, vertical
(:data:`CLEARANCE_RISES`) or away from the robot (:data:`CLEARANCE_REACHES`), that keep the
joint-space transits to and from it above the other pieces and away from the joint limits, and
otherwise the least bad of the first :data:`MAX_CANDIDATES`.

The IK is deterministic, so the planner remembers what it solved (:class:`_Memo`): a start
candidate by its point, yaw and seed, a line by its ends, yaw and start configuration, failures
included. A chain split in the air solves its first part's starts again, a slide carried as a hop
its start, and a game comes back to the same squares from the same start pose: those solves are
looked up instead of repeated, with the very same results.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from twin.core import motion_config
from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.hand import HandIK
from twin.robot.cartesian import limit_margin, solve_line
from twin.robot.trajectory import JointPath
from twin.robot.waypoints import Chain, Grip, Item, Line

#: Hand yaws tried (rad): the fingers close along one of the board's diagonals.
YAWS = tuple(motion_config.HAND_YAW + k * math.pi / 2 for k in range(4))

#: Start configurations of the IK (rad): the classic hand-down posture (wrist in front of the
#: TCP, far ranks), wrist-back postures for the near ranks on either side, and postures found by
#: a random search of the near ranks at the approach height (:func:`search_seeds`).
SEEDS: tuple[tuple[float, ...], ...] = (
    motion_config.NOMINAL_ARM_QPOS,
    (-0.40, 0.29, 0.58, -2.69, 2.50, 3.41, 0.79),
    (0.40, 0.29, -0.58, -2.69, -2.50, 3.41, -0.79),
    (1.09, -0.22, -1.06, -2.74, 2.76, 3.69, -2.77),
    (2.11, 0.20, -2.12, -2.74, -2.81, 3.68, -0.31),
    (1.16, -1.65, -1.46, -2.97, -1.48, 1.47, -2.15),
    (-1.16, -1.65, 1.46, -2.97, 1.48, 1.47, 2.15),
)

#: How many starts of a split chain's first part are tried with its (one) second part.
HEADS_PER_SPLIT = 3
#: How many plans of a chain the planner judges for collisions before taking the least bad.
MAX_CANDIDATES = 12
#: Rises (m) tried for the vertical approach and retreat lines that keep a transit's end high
#: above the other pieces (the near ranks reach less high, so smaller rises are tried too).
CLEARANCE_RISES = (0.10, 0.06, 0.03)
#: Horizontal reaches (m) away from the robot's base tried for the approach and retreat lines:
#: at the approach height the open fingers are above every piece, and a little further out the
#: arm is far from its joint limits, so the joint-space transit starts and ends benignly.
CLEARANCE_REACHES = (0.12, 0.08, 0.04)
#: Smallest joint-limit margin (rad) of a chain's start configuration.
START_MARGIN = 0.005
#: Most solves the planner remembers (each a few hundred bytes; a game needs some thousands).
MEMO_SIZE = 50_000


class _Memo:
    """Results of deterministic solves by their exact inputs, failures included (bounded)."""

    def __init__(self, size: int = MEMO_SIZE) -> None:
        self.size = size
        self.results: dict[tuple, object] = {}
        self.hits = 0

    @staticmethod
    def key(*parts: object) -> tuple:
        return tuple(np.asarray(p, dtype=float).tobytes() if isinstance(p, np.ndarray) else p
                     for p in parts)

    def get(self, key: tuple, solve):
        """Return the remembered result for ``key``, or ``solve()``'s (raising its error)."""
        if key in self.results:
            self.hits += 1
            result = self.results[key]
        else:
            try:
                result = solve()
            except UnreachablePoseError as exc:
                result = exc
            if len(self.results) >= self.size:
                self.results.clear()
            self.results[key] = result
        if isinstance(result, UnreachablePoseError):
            raise result
        return result


@dataclass(frozen=True)
class PlannedLine:
    """A line of the chain with its joint path.

    Attributes:
        line: The Cartesian line.
        path: Joint path along it.
        yaw: The hand's yaw on it.
    """

    line: Line
    path: JointPath
    yaw: float


@dataclass(frozen=True)
class Reconfigure:
    """A joint-space move between two configurations with the same TCP pose, piece in hand.

    Attributes:
        q_from: Arm joint angles before.
        q_to: Arm joint angles after.
        holding: Whether the gripper holds the piece meanwhile.
    """

    q_from: np.ndarray
    q_to: np.ndarray
    holding: bool


PlannedItem = PlannedLine | Grip | Reconfigure


@dataclass(frozen=True)
class PlannedChain:
    """A chain with joint paths for all its lines.

    Attributes:
        chain: The chain.
        items: Planned lines, grips and reconfigurations in order.
        reconfigurations: How many reconfigurations it needs.
    """

    chain: Chain
    items: tuple[PlannedItem, ...]
    reconfigurations: int

    @property
    def q_start(self) -> np.ndarray:
        """Arm joint angles at the chain's first point."""
        return next(i for i in self.items if isinstance(i, PlannedLine)).path.q[0]

    @property
    def q_end(self) -> np.ndarray:
        """Arm joint angles at the chain's last point."""
        return [i for i in self.items if isinstance(i, PlannedLine)][-1].path.q[-1]


class ArmPlanner:
    """Finds joint paths for chains (see the module docstring).

    Args:
        ik: The IK solver (default: a new :class:`HandIK`).
        seeds: Start configurations to try.
        board_yaw: The board's yaw in the world (rad): the hand's yaws follow its diagonals.
        hand_yaws: The hand's candidate yaws on the board (default :data:`YAWS`, the board's
            diagonals; :data:`~twin.core.motion_config.REAL_HAND_YAWS` closes the fingers
            along the ranks, as the real robot does).
    """

    def __init__(self, ik: HandIK | None = None,
                 seeds: tuple[tuple[float, ...], ...] = SEEDS, board_yaw: float = 0.0,
                 hand_yaws: tuple[float, ...] = YAWS) -> None:
        self.ik = ik or HandIK()
        self.memo = _Memo()
        #: Whether lines may be solved relaxed (:func:`twin.robot.cartesian.solve_line`): set
        #: by :func:`twin.robot.move.plan_chains` for a step no strict plan reaches.
        self.relaxed_lines = False
        self.seeds = tuple(np.asarray(s, dtype=float) for s in seeds)
        self.hand_yaws = tuple(hand_yaws)
        self.set_board_yaw(board_yaw)

    def set_board_yaw(self, board_yaw: float) -> None:
        """Turn the hand's candidate yaws with the board's (believed) yaw (rad)."""
        self.yaws = tuple(y + board_yaw for y in self.hand_yaws)

    def start_candidates(self, point: np.ndarray, q_current: np.ndarray | None,
                         yaws: tuple[float, ...] | None = None) -> list[tuple[np.ndarray, float]]:
        """Return (configuration, yaw) solutions at a point, nearest to ``q_current`` first."""
        yaws = self.yaws if yaws is None else yaws
        found: list[tuple[float, np.ndarray, float]] = []
        seeds = list(self.seeds) if q_current is None else [np.asarray(q_current)] + list(self.seeds)
        point = np.asarray(point, dtype=float)
        for seed in seeds:
            for yaw in yaws:
                try:
                    q = self._start(point, yaw, seed)
                except UnreachablePoseError:
                    continue
                if q is None:
                    continue
                if any(np.abs(q - other).max() < 0.05 and yaw == y for _, other, y in found):
                    continue
                ref = seed if q_current is None else q_current
                found.append((float(np.abs(q - ref).sum()), q, yaw))
        found.sort(key=lambda f: f[0])
        return [(q, yaw) for _, q, yaw in found]

    def _start(self, point: np.ndarray, yaw: float, seed: np.ndarray) -> np.ndarray | None:
        """Return the IK of a start point from a seed (None: too near a limit or colliding)."""
        def solve() -> np.ndarray | None:
            q = self.ik.solve(point, yaw, seed, max_iterations=120)
            if limit_margin(self.ik, q) < START_MARGIN or self.ik.self_collision(q):
                return None
            return q

        return self.memo.get(self.memo.key("start", point, float(yaw), seed), solve)

    def solve_line(self, start: np.ndarray, end: np.ndarray, yaw: float,
                   q_start: np.ndarray) -> JointPath:
        """Return :func:`twin.robot.cartesian.solve_line` of a line, remembered."""
        start, end, q_start = (np.asarray(a, dtype=float) for a in (start, end, q_start))
        relaxed = self.relaxed_lines
        return self.memo.get(self.memo.key("line" + "_relaxed" * relaxed, start, end,
                                           float(yaw), q_start),
                             lambda: solve_line(self.ik, start, end, yaw, q_start,
                                                relaxed=relaxed))

    def _follow(self, items: tuple[Item, ...], q0: np.ndarray, yaw: float,
                anchor_end: bool = False) -> list[PlannedItem]:
        """Solve the items' lines in order from ``q0``.

        With ``anchor_end``, ``q0`` is the configuration at the *end* of the first line, which
        is solved backwards (a descent is better conditioned at its bottom near the robot).
        """
        planned: list[PlannedItem] = []
        q = q0
        if anchor_end:
            first = items[0]
            assert isinstance(first, Line)
            back = self.solve_line(first.end, first.start, yaw, q0)
            path = JointPath(back.length - back.s[::-1], back.q[::-1].copy())
            planned.append(PlannedLine(first, path, yaw))
            items = items[1:]
        for item in items:
            if isinstance(item, Grip):
                planned.append(item)
                continue
            previous = next((p for p in reversed(planned) if isinstance(p, PlannedLine)), None)
            if previous is not None and _reverses(item, previous.line):
                # Back up the line just come down: the same path backwards.
                path = JointPath(previous.path.length - previous.path.s[::-1],
                                 previous.path.q[::-1].copy())
            else:
                path = self.solve_line(item.start, item.end, yaw, q)
            planned.append(PlannedLine(item, path, yaw))
            q = path.q[-1]
        return planned

    def _iter_part(self, items: tuple[Item, ...], q_current: np.ndarray | None,
                   errors: list[UnreachablePoseError]) -> Iterator[list[PlannedItem]]:
        """Yield the items' plans from each start candidate that can follow them all."""
        first = next(i for i in items if isinstance(i, Line)).start
        for q0, y in self.start_candidates(first, q_current):
            try:
                yield self._follow(items, q0, y)
            except UnreachablePoseError as exc:
                errors.append(exc)
        if isinstance(items[0], Line) and items[0].label == "descend":
            for q0, y in self.start_candidates(items[0].end, q_current):
                try:
                    yield self._follow(items, q0, y, anchor_end=True)
                except UnreachablePoseError as exc:
                    errors.append(exc)

    def _clearance_line(self, point: np.ndarray, q: np.ndarray, yaw: float, label: str,
                        offsets: tuple[np.ndarray, ...]) -> PlannedLine | None:
        """Return a line from a point to the first reachable ``point + offset`` (``retreat``),
        or from there to the point (``approach``); None if none is reachable."""
        for offset in offsets:
            away = point + offset
            try:
                out = self.solve_line(point, away, yaw, q)
            except UnreachablePoseError:
                continue
            if label == "retreat":
                return PlannedLine(Line(point, away, label, False), out, yaw)
            back = JointPath(out.length - out.s[::-1], out.q[::-1].copy())
            return PlannedLine(Line(away, point, label, False), back, yaw)
        return None

    def _padded(self, items: list[PlannedItem], mode: str) -> list[PlannedItem] | None:
        """Return the plan with an approach line before it and a retreat line after it.

        ``mode`` ``"up"``: vertical lines (:data:`CLEARANCE_RISES`); ``"out"``: horizontal
        lines away from the robot's base (:data:`CLEARANCE_REACHES`), which take the hand
        where the arm moves freely before the joint-space transit. None if neither end gets one.
        """
        lines = [i for i in items if isinstance(i, PlannedLine)]
        first, last = lines[0], lines[-1]
        ends = []
        for line, point, q in ((first, first.line.start, first.path.q[0]),
                               (last, last.line.end, last.path.q[-1])):
            if mode == "up":
                offsets = tuple(np.array([0.0, 0.0, r]) for r in CLEARANCE_RISES)
            else:
                radial = np.array([point[0], point[1], 0.0])
                radial /= max(float(np.linalg.norm(radial)), 1e-9)
                offsets = tuple(radial * r for r in CLEARANCE_REACHES)
            ends.append(offsets)
        approach = self._clearance_line(first.line.start, first.path.q[0], first.yaw,
                                        "approach", ends[0])
        retreat = self._clearance_line(last.line.end, last.path.q[-1], last.yaw, "retreat",
                                       ends[1])
        if approach is None and retreat is None:
            return None
        return [*([approach] if approach else []), *items, *([retreat] if retreat else [])]

    def _with_padding(self, chain: Chain, items: list[PlannedItem],
                      reconfigurations: int) -> Iterator[PlannedChain]:
        yield PlannedChain(chain, tuple(items), reconfigurations)
        for mode in ("up", "out"):
            padded = self._padded(items, mode)
            if padded is not None:
                yield PlannedChain(chain, tuple(padded), reconfigurations)

    def _iter_plans(self, chain: Chain, q_current: np.ndarray | None,
                    errors: list[UnreachablePoseError]) -> Iterator[PlannedChain]:
        for items in self._iter_part(chain.items, q_current, errors):
            yield from self._with_padding(chain, items, 0)
        for head_items, tail_items in _air_splits(chain.items):
            tail: list[PlannedItem] | None = None
            holding = next(i for i in tail_items if isinstance(i, Line)).holding
            for count, head in enumerate(self._iter_part(head_items, q_current, errors)):
                q_mid = [i for i in head if isinstance(i, PlannedLine)][-1].path.q[-1]
                if tail is None:  # the tail does not depend on the head: plan it once
                    tail = next(self._iter_part(tail_items, q_mid, errors), None)
                    if tail is None:
                        break
                q_tail = next(i for i in tail if isinstance(i, PlannedLine)).path.q[0]
                items = [*head, Reconfigure(q_mid, q_tail, holding), *tail]
                yield from self._with_padding(chain, items, 1)
                if count + 1 >= HEADS_PER_SPLIT:
                    break

    def plan(self, chain: Chain, q_current: np.ndarray | None = None,
             penalty: Callable[[PlannedChain], float] | None = None,
             max_candidates: int = MAX_CANDIDATES) -> PlannedChain:
        """Return joint paths for a chain, splitting it in the air if one start cannot do all.

        Args:
            chain: The chain.
            q_current: The arm's configuration before the chain (preferred start).
            penalty: Scores a plan's collisions (0: none); the first plan without any is taken,
                else the least bad of the first ``max_candidates``.
            max_candidates: How many plans ``penalty`` may judge.

        Raises:
            UnreachablePoseError: If no split of the chain can be followed either.
        """
        errors: list[UnreachablePoseError] = []
        best: tuple[float, PlannedChain] | None = None
        for count, planned in enumerate(self._iter_plans(chain, q_current, errors), 1):
            if penalty is None:
                return planned
            score = penalty(planned)
            if score <= 0.0:
                return planned
            if best is None or score < best[0]:
                best = (score, planned)
            if count >= max_candidates:
                break
        if best is not None:
            return best[1]
        raise errors[-1] if errors else UnreachablePoseError(
            f"the hand cannot point down at {np.round(chain.start, 3).tolist()} within the joint "
            "limits")


#: Fractions of the carry line at which a chain may be split (0: before it, 1: after it).
SPLIT_FRACTIONS = (0.5, 0.0, 1.0, 0.25, 0.75)


def _reverses(line: Line, previous: Line) -> bool:
    return bool(np.allclose(line.start, previous.end, atol=1e-9)
                and np.allclose(line.end, previous.start, atol=1e-9))


def _air_splits(items: tuple[Item, ...]) -> list[tuple[tuple[Item, ...], tuple[Item, ...]]]:
    """Return (head, tail) splits of a chain in the air: at fractions of its carry line."""
    index = next((k for k, i in enumerate(items) if isinstance(i, Line) and i.label == "carry"),
                 None)
    if index is None:
        return []
    carry = items[index]
    assert isinstance(carry, Line)
    splits = []
    for f in SPLIT_FRACTIONS:
        if f == 0.0:
            head, tail = items[:index], items[index:]
        elif f == 1.0:
            head, tail = items[:index + 1], items[index + 1:]
        else:
            mid = carry.start + f * (carry.end - carry.start)
            first = Line(carry.start, mid, "carry", carry.holding)
            second = Line(mid, carry.end, "carry", carry.holding)
            head, tail = (*items[:index], first), (second, *items[index + 1:])
        if any(isinstance(i, Line) for i in head) and any(isinstance(i, Line) for i in tail):
            splits.append((head, tail))
    return splits


def search_seeds(ik: HandIK, points: list[np.ndarray], tries: int = 40,
                 rng: np.random.Generator | None = None) -> list[np.ndarray]:
    """Return, for each point, the solution with the largest joint-limit margin from random starts.

    A tool to regenerate :data:`SEEDS` (it takes a few seconds per point).
    """
    rng = rng or np.random.default_rng(0)
    lo = ik.model.jnt_range[:7, 0]
    hi = ik.model.jnt_range[:7, 1]
    best = []
    for point in points:
        top: tuple[float, np.ndarray] | None = None
        for k in range(tries):
            seed = lo + (hi - lo) * rng.random(7)
            try:
                q = ik.solve(point, YAWS[k % len(YAWS)], seed)
            except UnreachablePoseError:
                continue
            margin = limit_margin(ik, q)
            if top is None or margin > top[0]:
                top = (margin, q)
        if top is not None:
            best.append(top[1])
    return best
