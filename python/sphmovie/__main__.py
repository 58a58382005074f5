"""``python3 -m sphmovie``: the package's usage; ``python3 -m sphmovie plot ...`` runs the
plot command line (the same as ``python3 -m sphmovie.plot ...``)."""

import sys

USAGE = """\
usage: python3 -m sphmovie.plot sweep SWEEP_CSV --out FILE [--out FILE ...] [--title T]
       python3 -m sphmovie.plot run RUN_DIR [--data DATA_DIR] --out FILE [--out FILE ...]
                                [--title T]

sphmovie's Python package (numpy + matplotlib).

  sweep   |error| against wall time for every err_* column of a sweep.csv, each run labelled
          with its settings, the Pareto front marked, runs that did not complete listed
  run     a run's metrics.csv against its references: Martin & Moyce (1952) for a dam break
          (--data: the folder with martin_moyce_1952_square_{front,height}.csv, default the
          source tree's tests/data), Stoker for a bore, energies and the largest speed otherwise

  --out FILE may be repeated; the extension chooses the format (png, pdf, svg, ...), each file is
  written atomically. Exit codes: 0 success, 2 bad input, 4 I/O error.

In Python:
  from sphmovie import Run, read_snapshot
  run = Run("out/dam_break")      # .metrics (dict of numpy columns), .info (run.json), .index,
  s = run.snapshot(-1)            # .snapshot(i), iteration, .case (case.toml)
  s.x, s.y, s.u, s.v, s.p, s.rho, s.kind, s.time, s.step
"""


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "plot":
        from .plot import main as plot_main

        return plot_main(argv[1:])
    if argv and argv[0] not in ("-h", "--help", "help"):
        print(f"python3 -m sphmovie: unknown command {argv[0]!r}\n", file=sys.stderr)
        print(USAGE, end="", file=sys.stderr)
        return 2
    print(USAGE, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
