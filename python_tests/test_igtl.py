"""OpenIGTLink (docs/igtl.md): `usvs serve` and `usvs run --igtl` over loopback against the
in-process run, and pyigtl (the Python OpenIGTLink of 3D Slicer and PLUS) as an independent peer
on either side. Lock-step, loopback only, every wait bounded."""

from __future__ import annotations

import json
import socket
import struct
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyigtl
import pytest
import yaml
from PIL import Image

from conftest import DEFAULT_CONFIG, LIVER, LIVER_CONFIG, LIVER_FRAMES, LIVER_SEED, needs_liver
from usvs_tools import cli, read_summary
from usvs_tools.imf_sweep import FRAME_PERIOD_S, PIXEL_MM, read_sweep, write_plus_sequence
from usvs_tools.logs import read_log

WAIT_S = 60  # every network wait of these tests ends within this


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def serve(cache_dir: Path, port: int, *extra: str) -> subprocess.Popen[str]:
    """`usvs serve` on \\p port, once it listens."""
    proc = subprocess.Popen(
        [str(cli.binary()), "serve", str(DEFAULT_CONFIG), "--port", str(port), "--set", f"volume.cache_dir={cache_dir}"]
        + list(extra),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stderr is not None
    for line in proc.stderr:
        if "serving on port" in line:
            return proc
    raise AssertionError(f"usvs serve did not start: exit {proc.wait(WAIT_S)}")


def thetau_deg(rotation: np.ndarray) -> np.ndarray:
    """The θu vector [deg] of a rotation matrix (vpThetaUVector's convention)."""
    angle = np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1))
    if angle < 1e-12:
        return np.zeros(3)
    axis = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0], rotation[1, 0] - rotation[0, 1]])
    return np.asarray(np.degrees(angle * axis / (2 * np.sin(angle))))


def pose_argument(wMp: np.ndarray) -> str:
    """`--pose` of a probe pose matrix with its translation in mm."""
    return ",".join(f"{x:.9f}" for x in [*wMp[:3, 3], *thetau_deg(wMp[:3, :3])])


def pose_matrix(position_mm: list[float], rotation_deg: list[float]) -> np.ndarray:
    """The 4×4 matrix [mm] of a config pose (θu in degrees)."""
    tu = np.radians(rotation_deg)
    angle = np.linalg.norm(tu)
    k = tu / angle if angle > 0 else np.zeros(3)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    M = np.eye(4)
    M[:3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    M[:3, 3] = position_mm
    return M


def image_to_world(wMp: np.ndarray, width: int, height: int, pixel_mm: float) -> np.ndarray:
    """pyigtl's ijk_to_world matrix [mm] of a B-scan at probe pose wMp [mm]: pixel (i, j) at
    wMp · ((i − (W − 1)/2)·s, j·s, 0) (method.md's probe frame)."""
    M = np.eye(4)
    M[:3, :3] = wMp[:3, :3] * pixel_mm
    M[:3, 3] = wMp[:3, :3] @ np.array([-(width - 1) / 2 * pixel_mm, 0, 0]) + wMp[:3, 3]
    return M


def test_run_over_igtl_matches_the_in_process_run(usvs, cache_dir, tmp_path):
    local = usvs("run", DEFAULT_CONFIG, "--out", tmp_path / "local", "--no-plots")
    port = free_port()
    server = serve(cache_dir, port)
    try:
        remote = usvs(
            "run",
            DEFAULT_CONFIG,
            "--igtl",
            f"127.0.0.1:{port}",
            "--out",
            tmp_path / "remote",
            "--no-plots",
            timeout=WAIT_S,
        )
        assert server.wait(WAIT_S) == 0
    finally:
        server.kill()
    a, b = read_summary(tmp_path / "local" / "summary.json"), read_summary(tmp_path / "remote" / "summary.json")
    assert (local.returncode, remote.returncode) == (0, 0), remote.stderr
    assert a["status"] == b["status"] == "converged"
    assert abs(a["iterations"] - b["iterations"]) <= 0.05 * a["iterations"]
    tolerance = np.array([0.1e-3, 0.1e-3, np.radians(0.5), 0.01 * a["s_desired"][3], 0.1e-3])
    assert np.all(np.abs(np.array(b["final_error"])) < tolerance)
    assert np.allclose(a["s_desired"], b["s_desired"], rtol=1e-6, atol=1e-9)


def test_a_pyigtl_client_receives_the_bscan_usvs_slice_draws(usvs, cache_dir, tmp_path):
    cfg = yaml.safe_load(DEFAULT_CONFIG.read_text())
    assert usvs("slice", DEFAULT_CONFIG, "--pose", "desired", "--out", tmp_path / "desired.png").returncode == 0
    expected = np.asarray(Image.open(tmp_path / "desired.png"))
    port = free_port()
    server = serve(cache_dir, port)
    client = pyigtl.OpenIGTLinkClient("127.0.0.1", port)
    try:
        image = client.wait_for_message("Image_Reference", timeout=WAIT_S)
        control = client.wait_for_message("UsvsControl", timeout=WAIT_S)
    finally:
        client.stop()
        server.kill()
    assert image is not None and control is not None
    assert control.string == "teach"
    assert image.image.shape == (1, *expected.shape)
    assert np.array_equal(image.image[0], expected)
    desired = cfg["probe"]["desired"]
    wMp = pose_matrix(desired["position_mm"], desired["rotation_deg"])
    width, height, pixel = cfg["image"]["width_px"], cfg["image"]["height_px"], cfg["image"]["pixel_mm"]
    assert np.allclose(image.ijk_to_world_matrix[:3, :], image_to_world(wMp, width, height, pixel)[:3, :], atol=1e-4)


CFG = yaml.safe_load(DEFAULT_CONFIG.read_text())
DT_S = 1 / CFG["servo"]["rate_hz"]


def sliced_frame(
    usvs: Callable[..., cli.UsvsResult], folder: Path, wMp: np.ndarray, k: int, timestamp_s: float
) -> pyigtl.ImageMessage:
    """The IMAGE of the default config's B-scan at probe pose wMp (`usvs slice`), frame k."""
    png = folder / f"frame{k}.png"
    assert usvs("slice", DEFAULT_CONFIG, "--pose", pose_argument(wMp), "--out", png).returncode == 0
    pixels = np.asarray(Image.open(png))[np.newaxis]
    image = CFG["image"]
    matrix = image_to_world(wMp, image["width_px"], image["height_px"], image["pixel_mm"])
    return pyigtl.ImageMessage(pixels, matrix, timestamp=timestamp_s, device_name="Image_Reference")


def config_pose(name: str) -> np.ndarray:
    """probe.<name> of the default config as a 4×4 matrix [mm]."""
    return pose_matrix(CFG["probe"][name]["position_mm"], CFG["probe"][name]["rotation_deg"])


def wait_for_client(server: pyigtl.OpenIGTLinkServer) -> None:
    deadline = time.time() + WAIT_S
    while not server.is_connected() and time.time() < deadline:
        time.sleep(0.01)


def answer(server: pyigtl.OpenIGTLinkServer) -> tuple[np.ndarray, dict]:
    """usvs's answer to a frame: its target pose [mm] and its command."""
    # pyigtl keeps the last message of each device; a frame's TRANSFORM comes before its STRING
    command = server.wait_for_message("UsvsCommand", timeout=WAIT_S)
    target = server.wait_for_message("ProbeToReferenceTarg", timeout=WAIT_S)
    assert target is not None and command is not None
    return np.array(target.matrix, dtype=float), json.loads(command.string)


def teach_and_start(server: pyigtl.OpenIGTLinkServer, frame: pyigtl.ImageMessage) -> None:
    """Sends `teach` and the frame, waits for `taught`, then sends `start`."""
    wait_for_client(server)
    server.send_message(pyigtl.StringMessage("teach", device_name="UsvsControl"))
    server.send_message(frame)
    _, taught = answer(server)
    assert taught["state"] == "taught", taught
    server.send_message(pyigtl.StringMessage("start", device_name="UsvsControl"))


def play_lock_step(
    usvs: Callable[..., cli.UsvsResult],
    folder: Path,
    server: pyigtl.OpenIGTLinkServer,
    run: subprocess.Popen[str],
    times: list[float],
) -> tuple[list[tuple[np.ndarray, np.ndarray, dict]], int]:
    """Teaches at probe.desired, then from probe.initial sends a B-scan at each time stamp, each
    at the target pose usvs answered the last with; stops the server. Returns (pose, target,
    command) per frame and the run's exit status."""
    commands = []
    try:
        teach_and_start(server, sliced_frame(usvs, folder, config_pose("desired"), 0, 1))
        wMp = config_pose("initial")
        for k, timestamp_s in enumerate(times, start=1):
            server.send_message(sliced_frame(usvs, folder, wMp, k, timestamp_s))
            target, command = answer(server)
            commands.append((wMp, target, command))
            wMp = target
    finally:
        server.stop()
        status = run.wait(WAIT_S)
    return commands, status


def test_a_pyigtl_server_plays_frames_lock_step_and_records_the_commands(usvs, tmp_path):
    port = free_port()
    server = pyigtl.OpenIGTLinkServer(port=port, local_server=True)
    run = start_igtl_run(
        port, tmp_path / "out", "--set", "igtl.max_frame_age_ms=30000"
    )  # a frame takes a `usvs slice` here
    commands, status = play_lock_step(usvs, tmp_path, server, run, [1 + k * DT_S for k in range(1, 5)])
    assert [c["iteration"] for _, _, c in commands] == [0, 1, 2, 3]
    for pose, target, c in commands:
        assert c["state"] == "servoing" and c["status"] == "running"
        v = np.array(c["v"])
        assert np.all(np.isfinite(v)) and np.linalg.norm(v[:3]) <= CFG["servo"]["max_linear_speed_mm_s"] * 1e-3 + 1e-12
        # target = pose ∘ exp(v·dt): to first order, the translation moves by R·v·dt [mm]
        step = pose[:3, :3] @ v[:3] * DT_S * 1e3
        assert np.allclose(target[:3, 3] - pose[:3, 3], step, atol=2e-3 + 0.05 * np.linalg.norm(step))
    # the server went away mid-run: the run stops connection_lost, exit 1, its log complete
    assert status == 1
    summary = read_summary(tmp_path / "out" / "summary.json")
    assert summary["status"] == "connection_lost"
    rows = (tmp_path / "out" / "log.csv").read_text().splitlines()
    assert len(rows) == 1 + 4


def test_a_frame_older_than_the_last_is_dropped_with_zero_velocity_and_counted(usvs, tmp_path):
    port = free_port()
    server = pyigtl.OpenIGTLinkServer(port=port, local_server=True)
    run = start_igtl_run(port, tmp_path / "out", "--set", "igtl.max_frame_age_ms=30000")
    times = [1 + DT_S, 1 + 0.5 * DT_S, 1 + 3 * DT_S]  # the second frame was taken before the first
    commands, status = play_lock_step(usvs, tmp_path, server, run, times)
    assert [c["iteration"] for _, _, c in commands] == [0, 1, 2]
    assert all(c["state"] == "servoing" and c["status"] == "running" for _, _, c in commands)
    (_, _, first), (pose, target, late), (_, _, after) = commands
    assert late["v"] == [0] * 6 and np.allclose(target, pose, atol=1e-4)  # the target is the pose: held
    assert np.linalg.norm(first["v"]) > 0 and np.linalg.norm(after["v"]) > 0
    assert status == 1
    summary = read_summary(tmp_path / "out" / "summary.json")
    assert summary["status"] == "connection_lost" and summary["out_of_order_frames"] == 1
    log = read_log(tmp_path / "out" / "log.csv")
    assert log["frame_dropped"].tolist() == [0, 1, 0] and log["contour_ok"].tolist() == [1, 0, 1]


def start_igtl_run(port: int, out: Path, *extra: str, config: Path = DEFAULT_CONFIG) -> subprocess.Popen[str]:
    """`usvs run` of config over OpenIGTLink to 127.0.0.1:port, writing to out, no plots; extra
    arguments appended (e.g. "--set", KEY=VALUE); stderr piped."""
    return subprocess.Popen(
        [
            str(cli.binary()),
            "run",
            str(config),
            "--igtl",
            f"127.0.0.1:{port}",
            "--out",
            str(out),
            "--no-plots",
            *extra,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def sets(assignments: list[str]) -> list[str]:
    """--set arguments of KEY=VALUE assignments."""
    return [a for s in assignments for a in ("--set", s)]


def accept_raw(port_holder: socket.socket) -> socket.socket:
    port_holder.settimeout(WAIT_S)
    conn, _ = port_holder.accept()
    conn.settimeout(WAIT_S)
    return conn


def read_messages(conn: socket.socket) -> list[tuple[str, str, bytes]]:
    """Every message until the peer closes: (type, device, body), parsed from the bytes."""
    data = b""
    while chunk := conn.recv(1 << 16):
        data += chunk
    messages = []
    while len(data) >= 58:
        version, kind, device, _, size, _ = struct.unpack("> H 12s 20s Q Q Q", data[:58])
        assert version == 1
        messages.append((kind.rstrip(b"\0").decode(), device.rstrip(b"\0").decode(), data[58 : 58 + size]))
        data = data[58 + size :]
    return messages


def test_a_silent_server_gets_a_stale_frame_status_message(usvs, tmp_path):
    listener = socket.create_server(("127.0.0.1", 0))
    port = listener.getsockname()[1]
    run = start_igtl_run(port, tmp_path / "out", "--set", "igtl.max_frame_age_ms=300")
    conn = accept_raw(listener)
    messages = read_messages(conn)  # usvs sends its stop, then closes
    assert run.wait(WAIT_S) == 1
    status = [body for kind, device, body in messages if kind == "STATUS" and device == "UsvsStatus"]
    assert len(status) == 1
    code, subcode, name = struct.unpack("> H q 20s", status[0][:30])
    text = status[0][30:].rstrip(b"\0").decode()
    assert (code, subcode) == (7, 0)  # OpenIGTLink's STATUS_TIME_OUT
    assert name.rstrip(b"\0").decode() == "stale_frame"
    assert "igtl.max_frame_age_ms" in text
    command = [json.loads(body[4:]) for kind, device, body in messages if kind == "STRING" and device == "UsvsCommand"]
    assert command[-1]["state"] == "stopped" and command[-1]["v"] == [0, 0, 0, 0, 0, 0]


@pytest.mark.parametrize("version", [2, 3])
def test_a_newer_header_version_stops_the_run_bad_message(tmp_path, version):
    listener = socket.create_server(("127.0.0.1", 0))
    port = listener.getsockname()[1]
    run = start_igtl_run(port, tmp_path / "out")
    conn = accept_raw(listener)
    body = struct.pack("> H H", 3, 5) + b"teach"
    conn.sendall(struct.pack("> H 12s 20s Q Q Q", version, b"STRING", b"UsvsControl", 0, len(body), 0) + body)
    messages = read_messages(conn)
    assert run.wait(WAIT_S) == 1
    assert any(kind == "STATUS" and b"bad_message" in body for kind, _, body in messages)
    assert run.stderr is not None and "header version" in run.stderr.read()


@pytest.mark.parametrize("endpoint", ["localhost", "localhost:0", ":18944", "localhost:port"])
def test_a_malformed_endpoint_is_bad_input(usvs, tmp_path, endpoint):
    r = usvs("run", DEFAULT_CONFIG, "--igtl", endpoint, "--out", tmp_path, cache=False, timeout=WAIT_S)
    assert r.returncode == 2
    assert "--igtl" in r.stderr and "HOST:PORT" in r.stderr


def test_no_server_ends_connection_lost(usvs, tmp_path):
    port = free_port()  # nothing listens there
    r = usvs("run", DEFAULT_CONFIG, "--igtl", f"127.0.0.1:{port}", "--out", tmp_path, cache=False, timeout=WAIT_S)
    assert r.returncode == 1
    assert "connection_lost" in r.stderr


def corrupted_crc() -> bytes:
    message = bytearray(pyigtl.StringMessage("teach", device_name="UsvsControl").pack())
    message[-1] ^= 0xFF  # the body no longer matches the header's CRC
    return bytes(message)


def oversized() -> bytes:
    return struct.pack("> H 12s 20s Q Q Q", 1, b"IMAGE", b"Image_Reference", 0, 1 << 40, 0)


def sixteen_bit_image() -> bytes:
    pixels = np.zeros((1, 256, 256), dtype=np.uint16)
    return bytes(pyigtl.ImageMessage(pixels, np.diag([0.2, 0.2, 0.2, 1]), device_name="Image_Reference").pack())


def sheared_image() -> bytes:
    pixels = np.zeros((1, 256, 256), dtype=np.uint8)
    j = 0.2 * np.array([np.sin(np.pi / 6), np.cos(np.pi / 6), 0])  # square 0.2 mm pixels, i and j at 60°
    ijk_to_world = np.array([[0.2, j[0], 0, 0], [0, j[1], 0, 0], [0, 0, 0.2, 0], [0, 0, 0, 1]])
    return bytes(pyigtl.ImageMessage(pixels, ijk_to_world, device_name="Image_Reference").pack())


@pytest.mark.parametrize(
    ("payload", "why"),
    [
        (corrupted_crc, "CRC"),
        (oversized, "bytes (at most"),
        (sixteen_bit_image, "8-bit grey"),
        (sheared_image, "orthonormal right-handed axes"),
    ],
    ids=["bad_crc", "oversized", "wrong_image_type", "sheared_axes"],
)
def test_a_bad_message_stops_the_run_with_zero_velocity(tmp_path, payload, why):
    listener = socket.create_server(("127.0.0.1", 0))
    port = listener.getsockname()[1]
    run = start_igtl_run(port, tmp_path / "out")
    conn = accept_raw(listener)
    conn.sendall(payload())
    messages = read_messages(conn)
    assert run.wait(WAIT_S) == 1
    assert run.stderr is not None
    stderr = run.stderr.read()
    assert "bad_message" in stderr and why in stderr, stderr
    commands = [json.loads(body[4:]) for kind, device, body in messages if kind == "STRING" and device == "UsvsCommand"]
    assert commands and commands[-1]["v"] == [0, 0, 0, 0, 0, 0] and commands[-1]["status"] == "bad_message"


def test_a_saved_desired_bscan_teaches_and_the_servo_starts_at_once(usvs, cache_dir, tmp_path):
    assert usvs("slice", DEFAULT_CONFIG, "--pose", "desired", "--out", tmp_path / "desired.png").returncode == 0
    local = usvs("run", DEFAULT_CONFIG, "--out", tmp_path / "local", "--no-plots", "--set", "servo.max_iterations=1")
    assert local.returncode == 1
    port = free_port()
    server = serve(cache_dir, port)
    try:
        remote = usvs(
            "run",
            DEFAULT_CONFIG,
            "--igtl",
            f"127.0.0.1:{port}",
            "--out",
            tmp_path / "remote",
            "--no-plots",
            "--set",
            f"servo.desired_image={tmp_path / 'desired.png'}",
            timeout=WAIT_S,
        )
        assert server.wait(WAIT_S) == 0
    finally:
        server.kill()
    assert remote.returncode == 0, remote.stderr
    assert "taught s* from servo.desired_image" in remote.stderr
    a, b = read_summary(tmp_path / "local" / "summary.json"), read_summary(tmp_path / "remote" / "summary.json")
    assert np.allclose(a["s_desired"], b["s_desired"], rtol=1e-12)  # the same B-scan: the same s*
    assert b["status"] == "converged"


def test_an_unreadable_desired_bscan_is_bad_input(usvs, tmp_path):
    r = usvs(
        "run",
        DEFAULT_CONFIG,
        "--igtl",
        "127.0.0.1:18944",
        "--out",
        tmp_path,
        "--set",
        f"servo.desired_image={tmp_path / 'none.png'}",
        cache=False,
    )
    assert r.returncode == 2
    assert "servo.desired_image" in r.stderr


def test_serve_delays_the_commands_as_the_in_process_robot_does(usvs, cache_dir, tmp_path):
    latency = ("--set", "servo.latency_frames=2")
    local = usvs("run", DEFAULT_CONFIG, "--out", tmp_path / "local", "--no-plots", *latency)
    port = free_port()
    server = serve(cache_dir, port, *latency)
    try:
        remote = usvs(
            "run", DEFAULT_CONFIG, "--igtl", f"127.0.0.1:{port}", "--out", tmp_path / "remote", "--no-plots", *latency
        )
        assert server.wait(WAIT_S) == 0
    finally:
        server.kill()
    a, b = read_summary(tmp_path / "local" / "summary.json"), read_summary(tmp_path / "remote" / "summary.json")
    assert (local.returncode, remote.returncode) == (0, 0), remote.stderr
    assert abs(a["iterations"] - b["iterations"]) <= 0.05 * a["iterations"]
    # Two frames of latency: the first move is the first command's, at the fourth frame.
    log = read_log(tmp_path / "remote" / "log.csv")
    position = np.column_stack([log["tx"], log["ty"], log["tz"]])
    assert np.abs(position[1:3] - position[0]).max() < 1e-9 < np.abs(position[3] - position[0]).max()


@needs_liver
def test_a_pyigtl_server_plays_the_real_liver_sweep_and_usvs_answers_as_its_replay(usvs, tmp_path):
    frames, rMi = read_sweep(LIVER)
    first, last = LIVER_FRAMES
    height, width = frames.shape[1:]
    # Both learn s* from the first frame saved as the desired B-scan (with the vessel's seed) and
    # servo from the next frame on, its contour started from the seed (contour.start: seed).
    desired = tmp_path / "desired.png"
    Image.fromarray(frames[first]).save(desired)
    seed = "contour.teach_seed_px=[" + ", ".join(map(str, LIVER_SEED)) + "]"
    teaching = [f"servo.desired_image={desired}", seed]
    played = range(first + 1, last + 1)
    sequence = tmp_path / "liver.seq.mha"
    write_plus_sequence(sequence, frames, rMi, ["OK" if k in played else "INVALID" for k in range(len(frames))])
    replay = usvs("replay", sequence, LIVER_CONFIG, *sets(teaching), "--out", tmp_path / "replay")
    assert replay.returncode == 0, replay.stderr

    geometry = [f"image.width_px={width}", f"image.height_px={height}", f"image.pixel_mm={PIXEL_MM}"]
    port = free_port()
    server = pyigtl.OpenIGTLinkServer(port=port, local_server=True)
    run = start_igtl_run(
        port, tmp_path / "igtl", *sets([*geometry, *teaching, "igtl.max_frame_age_ms=30000"]), config=LIVER_CONFIG
    )
    answers = []
    try:
        wait_for_client(server)
        for k in played:
            ijk_to_world = rMi[k].copy()  # PLUS's: pixel (0, 0) based; pyigtl sends OpenIGTLink's centre
            ijk_to_world[:3, 2] = np.cross(rMi[k][:3, 0], rMi[k][:3, 1]) / PIXEL_MM
            image = pyigtl.ImageMessage(
                frames[k][np.newaxis], ijk_to_world, timestamp=1 + k * FRAME_PERIOD_S, device_name="Image_Reference"
            )
            server.send_message(image)
            answers.append(answer(server))
    finally:
        server.stop()
        status = run.wait(WAIT_S)
    assert status == 1 and read_summary(tmp_path / "igtl" / "summary.json")["status"] == "connection_lost"
    assert [c["state"] for _, c in answers] == ["servoing"] * len(played)
    assert [c["iteration"] for _, c in answers] == list(range(len(played)))
    ours, theirs = read_log(tmp_path / "igtl" / "log.csv"), read_log(tmp_path / "replay" / "log.csv")
    assert np.all(ours["contour_ok"] == 1) and len(theirs["iter"]) == len(played)
    # The pose of each frame: pyigtl's centre-based IMAGE matrix read back into the probe frame
    # equals the replay's closed form from PLUS's matrix, to the float32 of the message.
    for name in ("tx", "ty", "tz", "tux", "tuy", "tuz"):
        np.testing.assert_allclose(ours[name], theirs[name], atol=1e-6, err_msg=name)
    # The same pixels: the same contours and features, to the pixel size's rounding (the replay's
    # from the matrices, ours the config's, PIXEL_MM).
    for name in ("xg", "yg", "alpha", "area", "l1", "xg_d", "yg_d", "alpha_d", "area_d", "l1_d", "contour_iterations"):
        np.testing.assert_allclose(ours[name], theirs[name], rtol=1e-8, atol=1e-12, err_msg=name)
    # The commands the replay wrote down are those sent over OpenIGTLink, to the poses' float32.
    replayed = np.genfromtxt(tmp_path / "replay" / "commands.csv", delimiter=",", names=True)
    v = np.array([c["v"] for _, c in answers])
    v_replay = np.column_stack([replayed[n] for n in ("vx", "vy", "vz", "wx", "wy", "wz")])
    np.testing.assert_allclose(v, v_replay, rtol=1e-4, atol=1e-4 * np.abs(v_replay).max())
    assert np.abs(v).max() > 0
