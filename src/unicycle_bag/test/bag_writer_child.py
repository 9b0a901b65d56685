"""Child process of the kill test: writes steps until killed (prints each checkpoint)."""

import sys
import time

from unicycle_bag.bag_writer import BagWriter

from bag_samples import PERIOD_NS, TOPICS, step_messages

writer = BagWriter(sys.argv[1], TOPICS)
writer.add_metadata('unicycle_run', {'seed': '1'})
print('open', flush=True)
k = 0
while True:
    for topic, data in step_messages(k).items():
        writer.write(topic, data, k * PERIOD_NS)
    k += 1
    if k % 50 == 0:
        print(k, flush=True)
    time.sleep(0.0005)
