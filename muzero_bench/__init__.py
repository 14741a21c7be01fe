"""Benchmarks of the search, the trainer and the services."""

import services  # noqa: F401  # before grpc: it turns gRPC's fork support off (services/__init__.py)
