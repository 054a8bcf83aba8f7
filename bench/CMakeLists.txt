# Benchmarks live apart from tests; each is its own program.
