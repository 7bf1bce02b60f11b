#!/usr/bin/env python3
"""Fetch the pinned MuJoCo C library from the PyPI wheel `mujoco==3.17.0`.

graspx links MuJoCo 3.17.0 through mujoco-rs. A fresh machine has no MuJoCo, but it has
pip, and the PyPI wheel ships `mujoco/libmujoco.so.3.17.0` and `mujoco/include/`. This
script downloads exactly one wheel (fixed Python tag and platform, so the bytes never
depend on the local interpreter), checks the wheel's and the library's SHA-256 against
the pins below, and unpacks the library and headers into `.mujoco/lib` and
`.mujoco/include`, next to the checked-in `mujoco.pc` that mujoco-rs's build script
finds through pkg-config. It is idempotent: a verified library is left alone.

Run by `build.rs`; runnable by hand: `python3 .mujoco/fetch.py`.
"""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile

VERSION = "3.17.0"
WHEEL = f"mujoco-{VERSION}-cp311-cp311-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl"
WHEEL_SHA256 = "d66928d86a2d1b601bbaa4dc11db50214d17d5301bb8afd84721313b67ff0874"
LIB = f"libmujoco.so.{VERSION}"
LIB_SHA256 = "23496b023ee80fb61ab71167e94bc649f9941710fde96b18bb8204fb332523ad"

HERE = os.path.dirname(os.path.abspath(__file__))
LIB_DIR = os.path.join(HERE, "lib")
INCLUDE_DIR = os.path.join(HERE, "include")


def sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def library_is_verified():
    path = os.path.join(LIB_DIR, LIB)
    return os.path.isfile(path) and sha256(path) == LIB_SHA256


def download_wheel(into):
    command = [
        sys.executable, "-m", "pip", "download", "--no-deps", "--only-binary=:all:",
        "--python-version", "3.11", "--implementation", "cp", "--abi", "cp311",
        "--platform", "manylinux_2_28_x86_64", "--disable-pip-version-check",
        "--quiet", "-d", into, f"mujoco=={VERSION}",
    ]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.exit(
            f"error: `pip download mujoco=={VERSION}` failed:\n{result.stdout}\n"
            "fix: make PyPI reachable for pip, or set MUJOCO_DYNAMIC_LINK_DIR to a MuJoCo "
            f"{VERSION} lib folder that holds libmujoco.so"
        )
    wheel = os.path.join(into, WHEEL)
    if not os.path.isfile(wheel):
        sys.exit(f"error: pip did not produce {WHEEL} (got {os.listdir(into)})")
    found = sha256(wheel)
    if found != WHEEL_SHA256:
        sys.exit(f"error: {WHEEL} has SHA-256 {found}, expected {WHEEL_SHA256}; refusing to use it")
    return wheel


def unpack(wheel):
    staging = tempfile.mkdtemp(dir=HERE, prefix=".unpack-")
    try:
        with zipfile.ZipFile(wheel) as archive:
            for member in archive.namelist():
                if member == f"mujoco/{LIB}" or member.startswith("mujoco/include/"):
                    archive.extract(member, staging)
        lib = os.path.join(staging, "mujoco", LIB)
        found = sha256(lib)
        if found != LIB_SHA256:
            sys.exit(f"error: {LIB} in the wheel has SHA-256 {found}, expected {LIB_SHA256}")
        os.makedirs(LIB_DIR, exist_ok=True)
        # Atomic replace: a concurrent build never sees a half-written library.
        os.replace(lib, os.path.join(LIB_DIR, LIB))
        link = os.path.join(LIB_DIR, "libmujoco.so")
        tmp_link = link + ".tmp"
        if os.path.lexists(tmp_link):
            os.remove(tmp_link)
        os.symlink(LIB, tmp_link)
        os.replace(tmp_link, link)
        shutil.rmtree(INCLUDE_DIR, ignore_errors=True)
        os.replace(os.path.join(staging, "mujoco", "include"), INCLUDE_DIR)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def main():
    if library_is_verified():
        return
    with tempfile.TemporaryDirectory() as download_dir:
        unpack(download_wheel(download_dir))
    if not library_is_verified():
        sys.exit("error: MuJoCo library failed verification after unpacking")
    print(f"fetched MuJoCo {VERSION} into {LIB_DIR}")


if __name__ == "__main__":
    main()
