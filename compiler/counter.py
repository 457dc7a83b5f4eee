"""The environment's counter-strategy for an unrealizable game, playable step by step.

The environment wins from ¬W, the dual fixpoint (thesis §2.2; Könighofer et al. 2009):

    ¬W = μZ. ⋁j νY. ⋀i μX. cpreₑ((¬Gj ∨ Z′) ∧ Y′ ∧ (Ji ∨ X′))
    cpreₑ(U) = ∃e′. (ρe ∧ ∀s′. (ρs → U))

The environment's memory is (k, j, i): the Z ring k it is in (the iterate that first contains the
state), the guarantee j it keeps the system from meeting, and the assumption i it is working to
fulfil.  In a state of X rank m it plays an input forcing (¬Gj ∨ Z_{k−1}′) ∧ Y′ ∧ (Ji ∨ X_{m−1}′):
every system answer either meets Gj only by falling into a lower Z ring, or stays in Y while the
environment fulfils Ji (then i advances) or gets closer to it.  So every play either ends with
the system unable to move (it has no answer ρs allows) or is a lasso on which the environment
meets every Ji and the system misses Gj.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from stride.compiler.bdd.protocol import Function
from stride.compiler.encode import SymbolicGame
from stride.compiler.ir import InitSemantics, Value
from stride.compiler.strategy import bits_msb_first

Progress = Callable[[str], None]


def cpre_env(sym: SymbolicGame, target: Function) -> Function:
    """∃e′. (ρe ∧ ∀s′. (ρs → target)) = ∃e′. (ρe ∧ ¬∃s′. (ρs ∧ ¬target))."""
    return sym.env_trans.exists_and(~sym.sys_trans.exists_and(~target))


@dataclass
class _Mode:
    """Per (Z ring k, guarantee j): the νY set and, per assumption i, the μX ranks."""

    k: int
    j: int
    y: Function
    ranks: list[list[Function]]
    z_below: Function


@dataclass
class Step:
    values: dict[str, Value]
    memory: tuple[int, int, int]
    """(k, j, i): Z ring, the guarantee being blocked, the assumption being fulfilled."""


@dataclass
class Play:
    steps: list[Step]
    outcome: str
    """``"deadlock"`` (the system had no legal answer), ``"lasso"`` (``loop_start`` marks where
    the repeated part begins) or ``"cut"`` (the step limit ran out)."""
    loop_start: int | None = None
    blocked_goal: int | None = None
    last_input: dict[str, Value] = field(default_factory=dict)
    """For a deadlock: the environment's input the system could not answer."""


class CounterStrategy:
    def __init__(self, sym: SymbolicGame, progress: Progress | None = None) -> None:
        self.sym = sym
        mgr = self.mgr = sym.mgr
        self.modes: list[_Mode] = []
        self.rings: list[Function] = []
        z = mgr.false
        k = 0
        while True:
            z_next = sym.prime(z)
            new_z = mgr.false
            for j, g in enumerate(sym.sys_live):
                y = mgr.true
                while True:
                    y_next = sym.prime(y)
                    new_y = mgr.true
                    ranks: list[list[Function]] = []
                    for a in sym.env_live:
                        x = mgr.false
                        seq: list[Function] = []
                        while True:
                            u = (~g | z_next) & y_next & (a | sym.prime(x))
                            new_x = cpre_env(sym, u)
                            if new_x == x:
                                break
                            seq.append(new_x)
                            x = new_x
                        ranks.append(seq)
                        new_y = new_y & x
                    if new_y == y:
                        break
                    y = new_y
                if y != mgr.false:
                    self.modes.append(_Mode(k, j, y, ranks, z))
                new_z = new_z | y
            if progress:
                progress(f"counter-strategy: Z ring {k}, {len(self.modes)} modes")
            if new_z == z:
                break
            self.rings.append(new_z)
            z = new_z
            k += 1
        self.losing = z
        self.env_names = [v.name for v in sym.game.env_vars]
        self.sys_names = [v.name for v in sym.game.sys_vars]
        self.names = [v.name for v in sym.game.variables]
        self.env_next_bits = bits_msb_first(sym, self.env_names, True)
        self.sys_next_bits = bits_msb_first(sym, self.sys_names, True)

    # ------------------------------------------------------------------------------------
    def _mode_of(self, state: dict[int, bool]) -> int | None:
        """The first mode (least Z ring) whose Y contains ``state``."""
        mgr = self.mgr
        best = None
        for n, mode in enumerate(self.modes):
            if mgr.restrict(mode.y, state) == mgr.false:
                continue
            if best is None or self.modes[best].k > mode.k:
                best = n
        return best

    def _rank(self, mode: _Mode, i: int, state: dict[int, bool]) -> int:
        for m, x in enumerate(mode.ranks[i]):
            if self.mgr.restrict(x, state) != self.mgr.false:
                return m
        raise AssertionError("state outside the environment's attractor")

    def env_move(self, state: dict[int, bool], mode_index: int, i: int) -> dict[int, bool]:
        """The environment's next input in ``state`` under memory (mode, i)."""
        sym, mgr = self.sym, self.mgr
        mode = self.modes[mode_index]
        m = self._rank(mode, i, state)
        below = mode.ranks[i][m - 1] if m > 0 else mgr.false
        g, a = sym.sys_live[mode.j], sym.env_live[i]
        u = (~g | sym.prime(mode.z_below)) & sym.prime(mode.y) & (a | sym.prime(below))
        u_s = mgr.restrict(u, state)
        rho_s = sym.sys_trans.restrict(state)
        bad = mgr.exists(rho_s & ~u_s, sym.sys_next)
        good = sym.env_trans.restrict(state) & ~bad
        choice = mgr.pick(good, self.env_next_bits)
        assert choice is not None, "counter-strategy has no move in a losing state"
        return choice

    def initial(self, init: InitSemantics) -> dict[int, bool] | None:
        """A losing initial state (the environment's choice of inputs, then the least system
        answer); ``None`` if the system has no initial answer at all."""
        sym, mgr = self.sym, self.mgr
        env_cur = bits_msb_first(sym, self.env_names, False)
        sys_cur = bits_msb_first(sym, self.sys_names, False)
        both = sym.env_init & sym.sys_init
        if init is InitSemantics.ROBOTICS:
            return mgr.pick(both & self.losing, env_cur + sys_cur)
        sys_vs = mgr.varset(sys_cur)
        env_ok = mgr.exists(sym.env_init, sys_vs)
        winning_answer = mgr.exists(both & ~self.losing, sys_vs)
        e = mgr.pick(env_ok & ~winning_answer, env_cur)
        if e is None:
            return None
        s = mgr.pick(mgr.restrict(both, e), sys_cur)
        return None if s is None else {**e, **s}

    def play(
        self,
        init: InitSemantics = InitSemantics.FORALL_EXISTS,
        max_steps: int = 40,
        system: Callable[[dict[int, bool], dict[int, bool]], dict[int, bool] | None] | None = None,
    ) -> Play:
        """Play the counter-strategy against a system that answers with ``system(state,
        input)`` (default: its least legal answer) until a deadlock, a lasso or ``max_steps``."""
        sym, mgr = self.sym, self.mgr
        to_cur = {n: c for vb in sym.bits.values() for c, n in zip(vb.cur, vb.nxt, strict=True)}
        state = self.initial(init)
        if state is None:
            return Play([], "deadlock")
        steps: list[Step] = []
        seen: dict[tuple[object, ...], int] = {}
        mode = self._mode_of(state)
        i = 0
        blocked = None
        while True:
            assert mode is not None, "the play left the environment's winning region"
            md = self.modes[mode]
            blocked = md.j
            key = (tuple(sorted(state.items())), md.k, md.j, i)
            steps.append(Step(sym.decode(state, self.names), (md.k, md.j, i)))
            if key in seen:
                steps.pop()
                return Play(steps, "lasso", seen[key], blocked)
            seen[key] = len(steps) - 1
            if len(steps) > max_steps:
                return Play(steps, "cut", None, blocked)
            inp = self.env_move(state, mode, i)
            if system is not None:
                answer = system(state, inp)
            else:
                answer = mgr.pick(sym.sys_trans.restrict({**state, **inp}), self.sys_next_bits)
            if answer is None:
                last = sym.decode(inp, self.env_names, primed=True)
                return Play(steps, "deadlock", None, blocked, last)
            trans = {**state, **inp, **answer}
            nxt = {to_cur[b]: v for b, v in {**inp, **answer}.items()}
            if mgr.restrict(sym.sys_live[md.j], trans) != mgr.false:
                mode = self._mode_of(nxt)          # fell to a lower Z ring
                i = 0
            elif mgr.restrict(sym.env_live[i], trans) != mgr.false:
                i = (i + 1) % len(sym.env_live)   # Ji met; the state stays in this mode's Y
            state = nxt
