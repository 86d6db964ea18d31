"""Speed and memory: throughput, replay-buffer memory, image rendering and training, time to success, the soak run."""
