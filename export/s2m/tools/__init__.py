"""Tools: the shared test vectors (vectors, life_vector), benchmarks (bench, quantize), and the measurements behind
the design notes (diagnose, unseen, live_baseline)."""
