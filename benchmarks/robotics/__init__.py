"""gymnasium-robotics: the tables and figure of the online runs (trained by ``benchmarks.paper.figure3``), maze coverage."""
