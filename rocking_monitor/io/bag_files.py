"""A bag as files: one MCAP file, or a rosbag2 folder (``metadata.yaml`` with its
``relative_file_paths``, or just ``*.mcap`` files, read in name order), each checked to be
MCAP; :class:`BagError` for every problem a user can cause, naming the file and what is
accepted."""

from __future__ import annotations

import pathlib
import re

import yaml

MAGIC = b'\x89MCAP0\r\n'


class BagError(Exception):
    """A bag that cannot be read as asked; the message says why and what is accepted."""


def _natural(path: pathlib.Path) -> list:
    """Sort key that puts run_2.mcap before run_10.mcap."""
    return [int(p) if p.isdigit() else p for p in re.split(r'(\d+)', path.name)]


def bag_files(path: str | pathlib.Path) -> list[pathlib.Path]:
    """The MCAP files of a bag (a file, or a rosbag2 folder)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise BagError(f'{path}: no such file or folder (expected an .mcap file or a rosbag2 '
                       f'folder)')
    if path.is_file():
        files = [path]
    else:
        meta = path / 'metadata.yaml'
        if meta.is_file():
            try:
                info = yaml.safe_load(meta.read_text())['rosbag2_bagfile_information']
                files = [path / p for p in info['relative_file_paths']]
            except (yaml.YAMLError, KeyError, TypeError) as err:
                raise BagError(f'{meta}: not a rosbag2 metadata file ({err})') from None
            if info.get('storage_identifier', 'mcap') != 'mcap':
                raise BagError(f'{path}: storage {info.get("storage_identifier")!r} is not '
                               f'supported (only mcap; convert sqlite3 bags with '
                               f'`ros2 bag convert`)')
        else:
            files = sorted(path.glob('*.mcap'), key=_natural)
        if not files:
            raise BagError(f'{path}: folder has no metadata.yaml and no .mcap files')
    for f in files:
        if not f.is_file():
            raise BagError(f'{f}: listed in the bag but missing')
        with open(f, 'rb') as stream:
            head = stream.read(len(MAGIC))
        if head != MAGIC:
            raise BagError(f'{f}: not an MCAP file (it does not start with the MCAP magic '
                           f'bytes; accepted: MCAP files and rosbag2 folders of them)')
    return files
