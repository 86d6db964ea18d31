"""
Interpreter start-up time with and without ``sb3_gcsl_zoo.pth``, the rl_zoo3 import hook (docs/zoo.md).

Alternates ``python -c pass`` runs with the installed ``.pth`` file present and renamed away (it is always restored)
and prints the medians::

    python -m benchmarks zoo_hook_startup --python /path/to/venv/bin/python --runs 200
"""

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _sb3_gcsl_zoo import PTH_NAME
from sb3_gcsl.common.validation import positive_int


def startup_seconds(python: str) -> float:
    """Wall-clock time of one ``python -c pass``."""
    start = time.perf_counter()
    subprocess.run([python, "-c", "pass"], check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--python", default=sys.executable, help="interpreter of an environment with sb3-gcsl installed")
    parser.add_argument("--runs", type=positive_int, default=200, help="runs per variant")
    args = parser.parse_args()

    list_site_dirs = "import site; print('\\n'.join(site.getsitepackages()))"
    site_dirs = subprocess.run([args.python, "-c", list_site_dirs], check=True, capture_output=True, text=True).stdout.split()
    pth = next(Path(folder, PTH_NAME) for folder in site_dirs if Path(folder, PTH_NAME).is_file())
    hidden = pth.with_suffix(".pth.off")
    times: dict[str, list[float]] = {"with hook": [], "without hook": []}
    for run in range(args.runs):
        for variant in ("with hook", "without hook") if run % 2 else ("without hook", "with hook"):
            if variant == "without hook":
                os.rename(pth, hidden)
            try:
                times[variant].append(startup_seconds(args.python))
            finally:
                if variant == "without hook":
                    os.rename(hidden, pth)

    medians = {variant: statistics.median(values) for variant, values in times.items()}
    print(f"{pth} ({args.runs} runs each, alternating)")
    print("variant | median ms")
    for variant, median in medians.items():
        print(f"{variant} | {1e3 * median:.2f}")
    print(f"ratio | {medians['with hook'] / medians['without hook']:.3f}")


if __name__ == "__main__":
    main()
