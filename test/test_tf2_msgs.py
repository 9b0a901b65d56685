"""The workspace's tf2_msgs is upstream's: same definitions, same RIHS01 type hashes.

RViz, Foxglove and tf2 match a topic's type by name and, since Jazzy, by type hash: a
``tf2_msgs/msg/TFMessage`` of ours must hash as the upstream one does.  The upstream value
is what every Jazzy tf2_msgs installation registers (it appears, e.g., in the graph of any
Jazzy system publishing /tf); rosbags computes it independently from its own copy of the
Jazzy definitions.
"""

from __future__ import annotations

import json
from pathlib import Path

from rosbags.typesys import Stores, get_typestore

from unicycle_bag.msg_definitions import message_definition, msg_file, type_description_hash

#: RIHS01 hash of ROS 2 Jazzy's tf2_msgs/msg/TFMessage (tf2_msgs 0.36.x)
UPSTREAM_TFMESSAGE = 'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087'


def test_tfmessage_has_the_upstream_type_hash():
    installed = type_description_hash('tf2_msgs/msg/TFMessage')
    assert installed == UPSTREAM_TFMESSAGE
    store = get_typestore(Stores.ROS2_JAZZY)
    assert store.hash_rihs01('tf2_msgs/msg/TFMessage') == UPSTREAM_TFMESSAGE
    assert type_description_hash('tf2_msgs/msg/TF2Error') == \
        store.hash_rihs01('tf2_msgs/msg/TF2Error')


def test_the_generated_python_type_is_the_installed_one():
    from tf2_msgs.msg import TFMessage
    path = Path(msg_file('tf2_msgs/msg/TFMessage'))
    doc = json.loads(path.with_suffix('.json').read_text())
    fields = doc['type_description_msg']['type_description']['fields']
    assert [f['name'] for f in fields] == ['transforms'] == \
        list(TFMessage.get_fields_and_field_types())
    assert message_definition('tf2_msgs/msg/TFMessage').startswith(
        'geometry_msgs/TransformStamped[] transforms')
