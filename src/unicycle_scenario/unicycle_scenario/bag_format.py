"""Names the recorder writes into a bag and the analysis reads back: one place for both.

The bag is a rosbag2 directory (``metadata.yaml`` + one MCAP file).  Beside the topics
(:mod:`unicycle_scenario.topics`) it carries an MCAP metadata record
:data:`RUN_METADATA_NAME` with the exact text of every params file and the scenario of the
run, ``key=value`` run information; a second record :data:`RUN_REPORT_METADATA_NAME`,
written when the recorder closes the bag, holds the time source's end-of-run report (key
:data:`RUN_REPORT_KEY`, the YAML text of :class:`unicycle_scenario.report.RunReport`, as
the time source's last ``/diagnostics`` status carried it); ``metadata.yaml`` carries
:data:`BAG_STATE_KEY` in ``custom_data`` (``recording`` while written, ``closed`` once
complete).
"""

from __future__ import annotations

__all__ = ['RUN_METADATA_NAME', 'BAG_STATE_KEY', 'BAG_STATE_RECORDING', 'BAG_STATE_CLOSED',
           'RUN_REPORT_KEY', 'RUN_REPORT_METADATA_NAME', 'FILE_KEY_PREFIX',
           'RECOVERED_KEY']

#: MCAP metadata record with the run's files and information.
RUN_METADATA_NAME = 'unicycle_run'
#: ``custom_data`` key of ``metadata.yaml``: the bag's state.
BAG_STATE_KEY = 'unicycle.bag_state'
BAG_STATE_RECORDING = 'recording'
BAG_STATE_CLOSED = 'closed'
#: key of the end-of-run report (YAML text): in the :data:`RUN_REPORT_METADATA_NAME` record,
#: and of the time source's ``/diagnostics`` status that carries it.
RUN_REPORT_KEY = 'run_report'
#: MCAP metadata record with the run's end report (written at close; absent from a bag
#: whose recorder was killed or that never saw the time source's final status).
RUN_REPORT_METADATA_NAME = 'unicycle_run_report'
#: ``custom_data`` key that ``recover_bag`` sets on a bag it rewrote.
RECOVERED_KEY = 'unicycle.recovered'
#: prefix of a file's key in the metadata record (``file:<absolute path>``).
FILE_KEY_PREFIX = 'file:'
