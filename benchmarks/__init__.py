"""uuvkit's benchmarks: uuvkit and its peers measured side by side in one run (`make bench`)."""
