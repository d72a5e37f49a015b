"""One module per ``uavplan`` command, each with ``NAME``, ``HELP``, ``add_arguments(parser)``
and ``run(args) -> exit code``; ``pipeline.cli`` builds the parser from ``COMMANDS`` and maps
errors to exit codes (``pipeline.commands.common``)."""

from uavplan.pipeline.commands import bench, experiments, log, mission, perceive, plan, replay

COMMANDS = (plan, bench, mission, replay, log, perceive, experiments)
