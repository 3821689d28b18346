"""Writing files so that no reader sees half of one, and removing what student code left
(autograder/storage.py)."""

import os
from pathlib import Path

import pytest

from autograder.storage import cache_dir, remove_tree, scratch_folder, write_atomically


def test_an_atomic_write_leaves_the_old_file_whole_when_it_fails(tmp_path, monkeypatch):
    path = tmp_path / "grades.json"
    write_atomically(path, "old")

    def broken(source, target):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError):
        write_atomically(path, "new")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["grades.json"]  # no temporary left


def test_an_atomic_write_makes_folders_and_takes_the_umasks_permissions(tmp_path):
    path = tmp_path / "deep" / "er" / "report.md"
    old = os.umask(0o022)
    try:
        write_atomically(path, b"bytes")
    finally:
        os.umask(old)
    assert path.read_bytes() == b"bytes"
    assert path.stat().st_mode & 0o777 == 0o644


def test_the_cache_folder_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("GRASPGRADE_CACHE", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine"
    monkeypatch.delenv("GRASPGRADE_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "graspgrade"


def test_a_tree_deeper_than_the_recursion_limit_with_a_link_out_is_removed(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.txt").write_text("mine")
    root = tmp_path / "run"
    folder = root
    for _ in range(1200):  # deeper than Python's recursion limit
        folder = folder / "d"
        folder.mkdir(parents=True)
    (root / "link").symlink_to(outside)
    remove_tree(root)
    assert not root.exists()
    assert (outside / "keep.txt").read_text() == "mine"  # a link is removed, not followed


def test_a_scratch_folder_is_gone_afterwards_even_after_a_failure():
    with pytest.raises(RuntimeError):
        with scratch_folder("graspgrade-test-") as scratch:
            Path(scratch, "left.txt").write_text("x")
            raise RuntimeError
    assert not Path(scratch).exists()
