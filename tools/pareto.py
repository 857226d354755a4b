"""The Pareto front of (cost, error) points: the points no other point beats in both, that is
the settings worth choosing when cheaper and more accurate are both wanted.

    import sys; sys.path.insert(0, "tools")
    from pareto import pareto_front
    pareto_front([(cost, error, label), ...])   # -> the front, by increasing cost

A point is on the front when every cheaper point has a larger error; of equal costs the smaller
error is kept. Used by bench/tradeoff.py.
"""


def pareto_front(points):
    """The (cost, error, ...) tuples on the front, by increasing cost (then error)."""
    front, best = [], float("inf")
    for point in sorted(points, key=lambda p: (p[0], p[1])):
        if point[1] < best:
            front.append(point)
            best = point[1]
    return front
