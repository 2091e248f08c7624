"""What the MotionBenchMaker peers' scripts (ompl_compare.py, vamp_compare.py) share with braco's
bench (`motion_bench_maker.rs`), so that their tables are read the same way."""

# The seven Panda sets, in the order the bench prints them.
SETS = ["table_pick", "table_under_pick", "bookshelf_small", "bookshelf_tall", "bookshelf_thin", "box", "cage"]


def percentile(xs, p):
    """The p-th quantile of xs by braco's bench's rule: the element at round((n − 1) p) of the
    sorted values (NaN when there are none)."""
    xs = sorted(xs)
    return xs[round((len(xs) - 1) * p)] if xs else float("nan")
