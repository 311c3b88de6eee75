#!/usr/bin/env python3
"""Writes tests/fuzz/corpus/<target>/ from tests/data and config/ (small cuts of the real files,
each with the target's selector byte in front) and from build-fuzz/bin/make_seeds (the formats
tests/data has no small example of). Run from the repository root after building the fuzz
preset's make_seeds target; the result is committed (keep it under ~200 KB)."""
import pathlib
import random
import shutil
import subprocess

root = pathlib.Path(__file__).resolve().parents[2]
corpus = root / "tests/fuzz/corpus"
targets = ["bvh", "csv", "yaml", "vendor", "cdr", "sample", "mcap"]
shutil.rmtree(corpus, ignore_errors=True)
for t in targets:
    (corpus / f"fuzz_{t}").mkdir(parents=True)


def put(target, name, selector, data):
    prefix = b"" if selector is None else bytes([selector])
    (corpus / f"fuzz_{target}" / name).write_bytes(prefix + data)


def head(path, lines):
    return b"".join((root / path).read_bytes().splitlines(keepends=True)[:lines])


# BVH: the whole hierarchy, then the first frames with the Frames count made to match.
for name in ["cmu_01_01_jumps_first4s", "cmu_10_03_kick_daz"]:
    text = (root / f"tests/data/mocap/{name}.bvh").read_bytes().splitlines(keepends=True)
    motion = next(i for i, l in enumerate(text) if l.strip() == b"MOTION")
    frames = 3
    body = text[: motion + 1] + [b"Frames: %d\n" % frames, text[motion + 2]] + text[motion + 3 : motion + 3 + frames]
    put("bvh", f"{name}.bvh", None, b"".join(body))

# YAML: selector = fuzz_yaml.cpp's reader index.
put("yaml", "body_default.yaml", 0, head("config/body/default.yaml", 400))
for s in ["full_body", "lower_body", "upper_body"]:
    put("yaml", f"sensors_{s}.yaml", 1, head(f"config/sensors/{s}.yaml", 400))
put("yaml", "vendor_legs.yaml", 2, head("tests/data/imu/xsens_dot/legs.yaml", 400))
put("yaml", "vendor_legs_as_labelled.yaml", 2, head("tests/data/imu/xsens_dot/legs_as_labelled.yaml", 400))
put("yaml", "vendor_right_leg.yaml", 2, head("tests/data/imu/xsens_mt/right_leg.yaml", 400))
put("yaml", "ros2_imu_example.yaml", 3, head("config/sensors/ros2_imu_example.yaml", 400))
for b in ["cmu", "daz"]:
    put("yaml", f"bvh_{b}.yaml", 4, head(f"config/bvh/{b}.yaml", 400))

# Vendor files: the header and the first samples; selector 0 = auto-detect, else fuzz_vendor.cpp's parser.
vendor = [
    ("xsens_mt", 1, "tests/data/imu/xsens_mt/MT_012005D6-000_sit_to_stand-000_00B421ED.txt", 20),
    ("xsens_mt_031", 1, "tests/data/imu/xsens_mt/MT_012005D6_031-000_00B421AF.txt", 14),
    ("xsens_dot", 2, "tests/data/imu/xsens_dot/Pelvis_20210820_202113_836.csv", 24),
    ("apdm", 3, "tests/data/imu/apdm/imuData01.csv", 8),
    ("opensense", 4, "tests/data/imu/opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto", 12),
]
for name, selector, path, lines in vendor:
    data = head(path, lines)
    put("vendor", f"{name}.auto", 0, data)
    put("vendor", f"{name}.direct", selector, data)
put("vendor", "opensense.yup", 5, head(vendor[-1][2], 12))

# fuzz_sample: operation programs (FuzzedDataProvider) from fixed pseudo-random bytes.
rng = random.Random(13)
for k in range(4):
    put("sample", f"program_{k}.bin", k, bytes(rng.randrange(256) for _ in range(1024 << k)))

# And one program that calibrates (auto): 35 exact ticks in the N-pose, 35 in the T-pose, 30 in the
# N-pose again. FuzzedDataProvider takes integers from the end of the input, so the bytes are
# written in reverse order of use: `now` (8 bytes), then per run of ticks: op 4, pose toggle
# (0 = toggle), ticks - 1, exact (odd).
used = [0] * 8 + [4, 1, 34, 1] + [4, 0, 34, 1] + [4, 0, 29, 1]
put("sample", "calibrate_auto.bin", 1, bytes(reversed(used)))

# The project's own writers: CSVs, CDR payloads, recording meta, MCAP files.
tmp = root / "build-fuzz/seeds"
shutil.rmtree(tmp, ignore_errors=True)
for t in ["csv", "cdr", "yaml", "mcap"]:
    (tmp / f"fuzz_{t}").mkdir(parents=True)
subprocess.run(["cmake", "--build", str(root / "build-fuzz"), "--target", "make_seeds"], check=True)
subprocess.run([str(root / "build-fuzz/bin/make_seeds"), str(tmp)], check=True)
for t in ["csv", "cdr", "yaml"]:
    for f in (tmp / f"fuzz_{t}").iterdir():
        shutil.copy(f, corpus / f"fuzz_{t}" / f.name)
for f in (tmp / "fuzz_mcap").iterdir():
    stem = f.name.removesuffix(".mcap.body")
    put("mcap", f"{stem}.mcap", 0, f.read_bytes())
    put("mcap", f"{stem}.recover.mcap", 1, f.read_bytes()[: len(f.read_bytes()) * 2 // 3])  # cut short

total = sum(f.stat().st_size for f in corpus.rglob("*") if f.is_file())
print(f"{corpus}: {total} bytes")
