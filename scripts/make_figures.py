"""Regenerate the README / docs figures from the command line tool.

Every figure comes from ``pathinvariant.cli.main([...])`` (the same code path as the
``pathinvariant`` command), run in this process into a temporary folder; the PNGs are
then copied to ``docs/figures/`` under the scenario's name:

- ``paper-sinusoid``, ``paper-circle-center``, ``paper-circle-outside``: the closed loop
  (``pathinvariant run``), ``<scenario>-scene.png`` (Fig. 4(a) style) and
  ``<scenario>-states.png`` (Fig. 4(b) style);
- ``paper-local-circle``: kappa_0 alone (the local-only branch of ``run``),
  ``paper-local-circle-overview.png``;
- ``pathinvariant check paper-sinusoid --plot``: ``paper-sinusoid-check.png``;
- with ``--gif``: ``pathinvariant run paper-circle-outside --animate``,
  ``paper-circle-outside.gif`` (off by default: about 4 MB and 3 minutes).

Run from the repository root:

    PYTHONPATH=src python scripts/make_figures.py [--out docs/figures] [--gif]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from pathinvariant.cli import main as cli

ROOT = Path(__file__).resolve().parent.parent
CLOSED_LOOP = ("paper-sinusoid", "paper-circle-center", "paper-circle-outside")
LOCAL = "paper-local-circle"
CHECKED = "paper-sinusoid"
ANIMATED = "paper-circle-outside"


def run_cli(argv: list[str]) -> None:
    """``pathinvariant ARGV``; a non-zero exit code stops the script."""
    print("pathinvariant " + " ".join(argv), flush=True)
    code = cli(["--debug", *argv])
    if code != 0:
        raise SystemExit(f"pathinvariant {' '.join(argv)}: exit code {code}")


def copy(source: Path, target: Path) -> Path:
    shutil.copyfile(source, target)
    print(f"  -> {target.relative_to(ROOT) if target.is_relative_to(ROOT) else target}")
    return target


def make_figures(out: Path, *, gif: bool = False) -> list[Path]:
    """Write every figure into ``out``; returns the files written."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with tempfile.TemporaryDirectory(prefix="pathinvariant-figures-") as tmp:
        tmp = Path(tmp)
        for name in CLOSED_LOOP:
            folder = tmp / name
            argv = ["run", name, "--out", str(folder), "--no-progress"]
            if gif and name == ANIMATED:
                argv.append("--animate")
            run_cli(argv)
            for figure in ("scene", "states"):
                written.append(copy(folder / f"{figure}.png", out / f"{name}-{figure}.png"))
            if gif and name == ANIMATED:
                written.append(copy(folder / "animation.gif", out / f"{name}.gif"))
        folder = tmp / LOCAL
        run_cli(["run", LOCAL, "--out", str(folder), "--no-progress"])
        written.append(copy(folder / "local_overview.png", out / f"{LOCAL}-overview.png"))
        check = tmp / f"{CHECKED}-check.png"
        run_cli(["check", CHECKED, "--plot", str(check)])
        written.append(copy(check, out / check.name))
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    parser.add_argument("--gif", action="store_true", help="also write the animation")
    args = parser.parse_args(argv)
    written = make_figures(args.out, gif=args.gif)
    print(f"{len(written)} files in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
