"""Learning from demonstrations on plain arrays: segmentation, task-space pool, DTW, GMM/GMR."""
