"""S2M-Net Web's Python side, by stage: shared (the TypeScript twins), model, train, eval, data, study, tools; paths
finds
the project's files."""
