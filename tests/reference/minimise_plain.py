"""Machine minimisation written plainly from the rule documented in ``compiler/strategy.py``'s
``minimise``: start from the nodes grouped by valuation (up to the transient inputs for
non-initial nodes), split blocks by (block, ((label, successor's block), ...)) until no block
splits, number blocks by their first node, keep the least goal of a block's nodes."""

from __future__ import annotations

from stride.compiler.machine import Machine


def minimise_plain(machine: Machine) -> Machine:
    n = machine.num_nodes
    initial = set(machine.initial)
    keep = [k for k, v in enumerate(machine.variables) if v.name not in machine.transient]

    def start(node: int) -> object:
        vals = machine.values[node]
        if not machine.transient:
            return vals
        return (tuple(vals[k] for k in keep), vals if node in initial else None)

    block = [start(m) for m in range(n)]
    while True:
        sig = [(block[m], tuple((lbl, block[s]) for lbl, s in machine.edges[m]))
               for m in range(n)]
        if len(set(sig)) == len(set(block)):
            break
        block = sig  # type: ignore[assignment]
    number: dict[object, int] = {}
    for m in range(n):
        number.setdefault(block[m], len(number))
    reps = {}
    for m in range(n):
        reps.setdefault(number[block[m]], m)
    count = len(number)
    return Machine(
        variables=machine.variables,
        inputs=machine.inputs,
        outputs=machine.outputs,
        values=tuple(machine.values[reps[b]] for b in range(count)),
        goal=tuple(min(machine.goal[m] for m in range(n) if number[block[m]] == b)
                   for b in range(count)),
        edges=tuple(tuple((lbl, number[block[s]]) for lbl, s in machine.edges[reps[b]])
                    for b in range(count)),
        initial=tuple(dict.fromkeys(number[block[m]] for m in machine.initial)),
        transient=machine.transient,
    )
