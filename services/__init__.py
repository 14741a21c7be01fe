"""The five services (actor, replay, reanalyze, learner, evaluator) and what they share.

gRPC's fork support is turned off here, before any module of the package imports grpc: with it
on (grpcio's default), a process with live channels that starts a child through a fork with a
preexec_fn (the launcher's parent-death signal) sometimes has that child abort between fork and
exec, "epoll_wait error: Bad file descriptor" (grpc/grpc issue 43055: the poller thread restarted
in the child meets the descriptors close_fds has closed). Nothing here uses gRPC across a fork:
the batch feeder is spawned. A value the user set is kept."""

import os

os.environ.setdefault("GRPC_ENABLE_FORK_SUPPORT", "false")
