"""The modules mirrored in TypeScript, each pinned to its twin by a shared vector in tests/vectors (see
s2m.tools.vectors): contracts, audio, features, marking, labels, geometry, post, meta, jsformat, life, and generate
(the browser pipeline's reference)."""
