#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus (fuzz/corpus/): small valid and nearly
valid inputs of every format, made with the writers of the bad-input corpus
(tests/corpus/make_corpus.py). The files are committed so that a fuzz run
starts from them; inputs that once found a bug (found_*) are kept beside them.

mesh/: one byte choosing the format (see mesh_reader_fuzzer.cpp), then the file.
pins/: two bytes of vertex count (little-endian), then the pin list."""
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # nothing written next to make_corpus.py
sys.path.insert(0, os.path.join(HERE, "..", "tests", "corpus"))
import make_corpus as formats  # noqa: E402

FORMATS = {"obj": 0, "off": 1, "ply": 2, "stl": 3, "gltf": 4, "glb": 5}


def write(folder, name, data):
    os.makedirs(os.path.join(HERE, "corpus", folder), exist_ok=True)
    with open(os.path.join(HERE, "corpus", folder, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def main():
    meshes = {"box.obj": formats.obj(), "box.off": formats.off(),
              "box_ascii.ply": formats.ply_ascii(), "box_binary.ply": formats.ply_binary(),
              "box_ascii.stl": formats.stl_ascii(), "box_binary.stl": formats.stl_binary(),
              "box.gltf": formats.gltf(), "box.glb": formats.glb(),
              "fin.obj": formats.FILES["fin.obj"],
              "slashes.obj": formats.obj().replace("f 1 3 4 2", "f 1/1/1 3//2 -5 2/4")}
    for name, data in meshes.items():
        raw = data if isinstance(data, bytes) else data.encode()
        write("mesh", name, bytes([FORMATS[name.rsplit(".", 1)[1]]]) + raw)
    pins = {"list.txt": (8, "# pins\n0, 2\n4-7 # the top\n"),
            "ranges.txt": (100, "0-9,20-29\t50\n99\n"),
            "garbage.txt": (8, "0 2\nfoo\n"),
            "huge.txt": (8, "99999999999999999999-3\n")}
    for name, (count, text) in pins.items():
        write("pins", name, struct.pack("<H", count) + text.encode())


if __name__ == "__main__":
    main()
