"""Independent references the benchmarks measure uavrelay against, written
from the paper and the model rather than from uavrelay's code: NumPy coverage
maps, the E-TD3 update and a training loop in PyTorch, a textbook TD3."""
