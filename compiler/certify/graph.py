"""Graph algorithms over a machine's edges in CSR form (``start``/``target`` lists)."""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence


def reachable(start: Sequence[int], target: Sequence[int], roots: Sequence[int]
              ) -> tuple[list[bool], list[int]]:
    """Nodes reachable from ``roots`` (a flag per node) and a BFS parent per node (-1 at roots
    and unreached nodes)."""
    n = len(start) - 1
    seen = [False] * n
    parent = [-1] * n
    queue: deque[int] = deque()
    for r in roots:
        if not seen[r]:
            seen[r] = True
            queue.append(r)
    while queue:
        u = queue.popleft()
        for k in range(start[u], start[u + 1]):
            v = target[k]
            if not seen[v]:
                seen[v] = True
                parent[v] = u
                queue.append(v)
    return seen, parent


def path_to(parent: Sequence[int], node: int) -> list[int]:
    path = [node]
    while parent[path[-1]] != -1:
        path.append(parent[path[-1]])
    path.reverse()
    return path


def strongly_connected(start: Sequence[int], target: Sequence[int], keep: Sequence[bool],
                       nodes: Sequence[int]) -> list[int]:
    """Tarjan's algorithm (iterative) over ``nodes`` and the edges ``k`` with ``keep[k]``.
    Returns a component number per node (-1 for nodes not in ``nodes``)."""
    n = len(start) - 1
    index = [-1] * n
    low = [0] * n
    comp = [-1] * n
    on_stack = [False] * n
    stack: list[int] = []
    counter = 0
    ncomp = 0
    for root in nodes:
        if index[root] != -1:
            continue
        work = [(root, start[root])]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        while work:
            u, k = work[-1]
            end = start[u + 1]
            while k < end and not keep[k]:
                k += 1
            if k < end:
                work[-1] = (u, k + 1)
                v = target[k]
                if index[v] == -1:
                    index[v] = low[v] = counter
                    counter += 1
                    stack.append(v)
                    on_stack[v] = True
                    work.append((v, start[v]))
                elif on_stack[v] and index[v] < low[u]:
                    low[u] = index[v]
                continue
            work.pop()
            if work:
                p = work[-1][0]
                if low[u] < low[p]:
                    low[p] = low[u]
            if low[u] == index[u]:
                while True:
                    w = stack.pop()
                    on_stack[w] = False
                    comp[w] = ncomp
                    if w == u:
                        break
                ncomp += 1
    return comp


def bfs_within(start: Sequence[int], target: Sequence[int], allowed: Sequence[bool],
               source: int, goal_edges: set[int]) -> list[int] | None:
    """Shortest list of edge indices (over allowed edges) from ``source`` ending with an edge in
    ``goal_edges``; ``None`` when there is none."""
    parent: dict[int, int] = {source: -1}
    via: dict[int, int] = {}
    queue: deque[int] = deque([source])
    while queue:
        u = queue.popleft()
        for k in range(start[u], start[u + 1]):
            if not allowed[k]:
                continue
            if k in goal_edges:
                edges = [k]
                while u != source:
                    edges.append(via[u])
                    u = parent[u]
                edges.reverse()
                return edges
            v = target[k]
            if v not in parent:
                parent[v] = u
                via[v] = k
                queue.append(v)
    return None
