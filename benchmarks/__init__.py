"""
The lab: the runs behind every published result of sb3-gcsl, their CSV summaries (``results/``) and the tables and
figures made from them. It imports the library and is never imported by it; nothing here is installed with the package.

One entry point, run from the repository root::

    python -m benchmarks --list              # the suites and the modules
    python -m benchmarks suite NAME          # every run of a suite (resumable: done rows are skipped), then its tables
    python -m benchmarks tables              # every published table and figure, from the CSVs
    python -m benchmarks MODULE [ARGS ...]   # one module's own command line (python -m benchmarks MODULE --help)

The suites are listed once, declaratively, in :mod:`benchmarks.suites`.
"""
