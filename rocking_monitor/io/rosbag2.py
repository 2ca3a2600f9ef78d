"""The rosbag2 side of a recording, without a ROS runtime: QoS profiles as rosbag2 writes them
(``offered_qos_profiles``) and the bag folder's ``metadata.yaml`` (format version 9).

rosbag2 stores each topic's offered QoS as a YAML list of profiles with every policy spelled
out (``history``, ``depth``, ``reliability``, ``durability``, ``deadline``, ``lifespan``,
``liveliness``, ``liveliness_lease_duration``, ``avoid_ros_namespace_conventions``); its
readers (and rosbags) look each key up, so none may be missing. An infinite duration is
``RMW_DURATION_INFINITE``, ``{sec: 9223372036, nsec: 854775807}``, which is what DDS reports
for a publisher that left deadline, lifespan and lease at their defaults.
"""

from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass, field

import yaml

INFINITE = {'sec': 9223372036, 'nsec': 854775807}
METADATA_VERSION = 9
# the policy names rosbag2 (format 9) writes; 'unknown' is what DDS discovery reports for a
# remote publisher's history
HISTORIES = ('keep_last', 'keep_all', 'system_default', 'unknown')
RELIABILITIES = ('reliable', 'best_effort', 'system_default', 'best_available', 'unknown')
DURABILITIES = ('volatile', 'transient_local', 'system_default', 'best_available', 'unknown')


def qos_profile(depth: int, reliability: str = 'reliable', durability: str = 'volatile',
                history: str = 'keep_last', deadline: dict | None = None,
                lifespan: dict | None = None, liveliness: str = 'automatic',
                lease: dict | None = None) -> dict:
    """One QoS profile with every key rosbag2 writes (durations ``{sec, nsec}``, infinite by
    default)."""
    for name, value, accepted in (('history', history, HISTORIES),
                                  ('reliability', reliability, RELIABILITIES),
                                  ('durability', durability, DURABILITIES)):
        if value not in accepted:
            raise ValueError(f'{name} must be one of {", ".join(accepted)} (got {value!r})')
    return {'history': history, 'depth': int(depth), 'reliability': reliability,
            'durability': durability, 'deadline': dict(deadline or INFINITE),
            'lifespan': dict(lifespan or INFINITE), 'liveliness': liveliness,
            'liveliness_lease_duration': dict(lease or INFINITE),
            'avoid_ros_namespace_conventions': False}


def qos_yaml(profiles: list[dict]) -> str:
    """The ``offered_qos_profiles`` string of an MCAP channel (a YAML list)."""
    return yaml.safe_dump(profiles, sort_keys=False, default_flow_style=False)


# What the project's own publishers offer (the node builds its QoS from these too).
def sensor_profile(depth: int) -> dict:
    """Sensor-data QoS (best effort, volatile) of ``depth`` samples: the deck input."""
    return qos_profile(depth, reliability='best_effort')


def states_profile(n_objects: int) -> dict:
    """``~/states``: reliable, 100 states per object, so a consumer that lags for a moment
    loses none."""
    return qos_profile(100 * max(1, n_objects))


def array_profile() -> dict:
    """``~/state_array``: reliable, 100 samples deep."""
    return qos_profile(100)


def alerts_profile(n_objects: int) -> dict:
    """``~/alerts``: reliable and transient local, one per object, so a late subscriber gets
    every object's current level."""
    return qos_profile(max(1, n_objects), durability='transient_local')


def forecast_profile(n_objects: int) -> dict:
    """``~/forecast`` and ``~/forecast_alerts``: as the alerts, so a late subscriber gets
    every object's latest forecast (the node and a replay record this one)."""
    return alerts_profile(n_objects)


@dataclass
class _Topic:
    name: str
    type: str
    qos: str
    count: int = 0


@dataclass
class _File:
    path: str
    start_ns: int | None = None
    end_ns: int | None = None
    count: int = 0


@dataclass
class BagMetadata:
    """What a bag folder's ``metadata.yaml`` says, kept up to date while recording."""

    topics: dict[str, _Topic] = field(default_factory=dict)
    files: list[_File] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)

    def add_file(self, path: pathlib.Path) -> None:
        self.files.append(_File(path.name))

    def add_message(self, topic: str, datatype: str, qos: str, log_time_ns: int,
                    count: int = 1, last_ns: int | None = None) -> None:
        """Count ``count`` messages of ``topic`` logged from ``log_time_ns`` to ``last_ns``."""
        entry = self.topics.get(topic)
        if entry is None:
            entry = self.topics[topic] = _Topic(topic, datatype, qos)
        entry.count += count
        f = self.files[-1]
        f.count += count
        first, last = log_time_ns, log_time_ns if last_ns is None else last_ns
        f.start_ns = first if f.start_ns is None else min(f.start_ns, first, last)
        f.end_ns = last if f.end_ns is None else max(f.end_ns, first, last)

    def document(self) -> dict:
        """The ``metadata.yaml`` content (rosbag2 format version 9)."""
        starts = [f.start_ns for f in self.files if f.start_ns is not None]
        ends = [f.end_ns for f in self.files if f.end_ns is not None]
        start = min(starts) if starts else 0
        duration = max(ends) - start if ends else 0
        return {'rosbag2_bagfile_information': {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(f.count for f in self.files),
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.type,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': yaml.safe_load(t.qos) or [],
                                    'type_description_hash': ''},
                 'message_count': t.count}
                for t in self.topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [f.path for f in self.files],
            'files': [{'path': f.path,
                       'starting_time': {'nanoseconds_since_epoch': f.start_ns or 0},
                       'duration': {'nanoseconds': (f.end_ns or 0) - (f.start_ns or 0)},
                       'message_count': f.count} for f in self.files],
            'custom_data': dict(self.custom_data) or None,
            'ros_distro': 'kilted',
        }}

    def write(self, folder: pathlib.Path) -> None:
        """Write ``folder/metadata.yaml`` atomically (a reader never sees half a file)."""
        tmp = folder / 'metadata.yaml.tmp'
        tmp.write_text(yaml.safe_dump(self.document(), sort_keys=False))
        os.replace(tmp, folder / 'metadata.yaml')
