"""Names the recorder writes into a bag and the analysis reads back: one place for both.

The bag is a rosbag2 directory (``metadata.yaml`` + one MCAP file).  Beside the topics
(:mod:`unicycle_scenario.topics`) it carries an MCAP metadata record
:data:`RUN_METADATA_NAME` with the exact text of every params file and the scenario of the
run, ``key=value`` run information, and the run's end report
(:data:`RUN_REPORT_KEY`); ``metadata.yaml`` carries :data:`BAG_STATE_KEY` in
``custom_data`` (``recording`` while written, ``closed`` once complete).
"""

from __future__ import annotations

__all__ = ['RUN_METADATA_NAME', 'BAG_STATE_KEY', 'BAG_STATE_RECORDING', 'BAG_STATE_CLOSED',
           'RUN_REPORT_KEY', 'FILE_KEY_PREFIX']

#: MCAP metadata record with the run's files and information.
RUN_METADATA_NAME = 'unicycle_run'
#: ``custom_data`` key of ``metadata.yaml``: the bag's state.
BAG_STATE_KEY = 'unicycle.bag_state'
BAG_STATE_RECORDING = 'recording'
BAG_STATE_CLOSED = 'closed'
#: key of the end-of-run report (YAML text) in the :data:`RUN_METADATA_NAME` record.
RUN_REPORT_KEY = 'run_report'
#: prefix of a file's key in the metadata record (``file:<absolute path>``).
FILE_KEY_PREFIX = 'file:'
