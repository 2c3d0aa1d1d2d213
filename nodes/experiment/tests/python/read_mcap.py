"""Independent check of an ESLAS MCAP recording: the `mcap` reader with `mcap-ros2-support`
(which parses the ros2msg schema text itself and decodes the CDR) prints, as JSON, per topic
the schema name, the message count and the first message's fields."""
import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def plain(v):
    if isinstance(v, (int, float, str, bool)) or v is None:
        return v
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if hasattr(v, "__slots__"):
        return {k: plain(getattr(v, k)) for k in v.__slots__}
    return {k: plain(x) for k, x in vars(v).items() if not k.startswith("_")}


out = {}
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    for schema, channel, _message, decoded in reader.iter_decoded_messages():
        entry = out.setdefault(channel.topic, {"schema": schema.name, "count": 0, "first": plain(decoded)})
        entry["count"] += 1
print(json.dumps(out))
