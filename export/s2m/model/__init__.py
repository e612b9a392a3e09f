"""The generators and their losses: the paper's S2M-Net (s2mnet), the Jin et al. 2019 baseline, the non-regressive
gesture generators and their codebook, the configurations, and the ONNX export with its metadata."""
