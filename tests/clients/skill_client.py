#!/usr/bin/env python3
"""A client of the V+ skill server (tests/vplus/server/skill_server.v2), the way PC software
talks to a controller: it starts `rpl run` on the server program, connects over TCP, sends
CR-LF terminated commands "id:skill:params", waits for every answer and checks the poses the
server reports against `rpl fk`.

Standard library only (asyncio streams). Every wait is bounded; any failure exits non-zero
with the reason on stderr.

    python3 skill_client.py [--rpl PATH] SCENARIO

Scenarios: moves, disconnect, garbage, ten, port-in-use, replay, monitor (see each
function).
"""

import argparse
import asyncio
import json
import math
import os
import random
import re
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SERVER = HERE.parent / "vplus" / "server" / "skill_server.v2"
ROBOT = "puma560"
# Seconds any single wait may take (a server answer, the server's start or end).
PATIENCE = 60.0
# Answers carry 3 decimals; the arm ends exactly on its target.
TOLERANCE = 2e-3


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


# ---------------------------------------------------------------- poses


def zyz(yaw, pitch, roll):
    """V+ TRANS angles: R = Rz(yaw) Ry(pitch) Rz(roll), degrees."""
    a, b, c = (math.radians(v) for v in (yaw, pitch, roll))
    ca, sa, cb, sb, cc, sc = (math.cos(a), math.sin(a), math.cos(b), math.sin(b),
                              math.cos(c), math.sin(c))
    return [
        [ca * cb * cc - sa * sc, -ca * cb * sc - sa * cc, ca * sb],
        [sa * cb * cc + ca * sc, -sa * cb * sc + ca * cc, sa * sb],
        [-sb * cc, sb * sc, cb],
    ]


def same_pose(a, b, tolerance=TOLERANCE):
    """Two poses (x, y, z, yaw, pitch, roll): positions within tolerance mm and rotation
    matrices within tolerance (angles such as roll 180 and -180 are the same rotation)."""
    if any(abs(p - q) > tolerance for p, q in zip(a[:3], b[:3])):
        return False
    ra, rb = zyz(*a[3:]), zyz(*b[3:])
    return all(abs(ra[i][j] - rb[i][j]) < tolerance for i in range(3) for j in range(3))


def fk(rpl, joints):
    """The tool pose `rpl fk` gives for the joints."""
    text = ",".join(f"{j:g}" for j in joints)
    out = subprocess.run(
        [rpl, "fk", "--robot", ROBOT, "--joints", text, "--json"],
        capture_output=True, text=True, timeout=PATIENCE, check=True,
    ).stdout
    return json.loads(out)["trans"]


# A pose of the PUMA 560 well inside its limits (robots/puma560.toml) and away from the wrist
# singularity (joint 5 = 0).
BASE = [10, 45, -120, 20, 50, 30]


def random_joints(rng, spread=20.0):
    """Joints within `spread` degrees of BASE: short moves, so that a session of many
    commands takes seconds of (real) time."""
    return [round(b + rng.uniform(-spread, spread), 1) for b in BASE]


def check_trace(path, final_pose, dt=0.004):
    """The run's trace is consistent: one row per control period (t goes up by dt), every
    value a finite number, and its last row's tool pose the pose the server last answered."""
    lines = Path(path).read_text().splitlines()
    header = lines[0].split(",")
    check(header[:2] == ["t", "j1"], f"trace header {header}")
    rows = [[float(v) for v in line.split(",")] for line in lines[1:]]
    check(len(rows) > 1, "an empty trace")
    for k, row in enumerate(rows):
        check(len(row) == len(header), f"trace row {k + 1}: {len(row)} values")
        check(all(math.isfinite(v) for v in row), f"trace row {k + 1}: {row}")
        check(abs(row[0] - k * dt) < 1e-5, f"trace row {k + 1} at t={row[0]}, expected {k * dt}")
    last = rows[-1]
    pose = [last[header.index(name)] for name in ("x", "y", "z", "yaw", "pitch", "roll")]
    check(same_pose(pose, final_pose), f"the trace ends at {pose}, the server answered {final_pose}")


# ---------------------------------------------------------------- the server


class Server:
    """`rpl run` of the skill server with a setup module of our own (port, clients)."""

    def __init__(self, rpl, work, port=0, clients=10, extra=(), monitor=None):
        self.rpl = rpl
        self.work = Path(work)
        self.port = port
        self.clients = clients
        self.extra = list(extra)
        # The lines of a scripted `rpl repl` session to run the server in, instead of
        # `rpl run`.
        self.monitor = monitor
        self.process = None
        self.stdout = []
        self.stderr = []

    async def start(self, wait_for_port=True):
        config = self.work / "config.v2"
        config.write_text(
            f".REALS\nsrv.port {self.port}\nsrv.clients {self.clients}\n.END\n"
        )
        command = "run" if self.monitor is None else "repl"
        self.process = await asyncio.create_subprocess_exec(
            self.rpl, command, str(SERVER), str(config), "--disk", str(self.work / "disk"),
            *self.extra,
            stdin=asyncio.subprocess.DEVNULL if self.monitor is None else asyncio.subprocess.PIPE,
            stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE,
        )
        if self.monitor is not None:
            # The whole script at once: the monitor reads the next line when EXECUTE's
            # program has ended.
            self.process.stdin.write("".join(f"{line}\n" for line in self.monitor).encode())
            await self.process.stdin.drain()
            self.process.stdin.close()
        self._readers = [
            asyncio.ensure_future(self._pump(self.process.stdout, self.stdout)),
            asyncio.ensure_future(self._pump(self.process.stderr, self.stderr)),
        ]
        if wait_for_port:
            self.port = await self.wait_line(
                self.stderr, r"listening on 127\.0\.0\.1:(\d+)", convert=int
            )

    async def _pump(self, stream, lines):
        while True:
            line = await stream.readline()
            if not line:
                return
            lines.append(line.decode("latin-1").rstrip("\n"))

    async def wait_line(self, lines, pattern, convert=str):
        """The first group of the first line matching `pattern` (waits for it)."""
        regex = re.compile(pattern)

        async def look():
            seen = 0
            while True:
                for line in lines[seen:]:
                    match = regex.search(line)
                    if match:
                        return convert(match.group(1)) if match.groups() else line
                seen = len(lines)
                if self.process.returncode is not None:
                    raise Failure(f"rpl ended before {pattern!r}:\n" + self.transcript())
                await asyncio.sleep(0.01)

        try:
            return await asyncio.wait_for(look(), PATIENCE)
        except asyncio.TimeoutError:
            raise Failure(f"no line {pattern!r} within {PATIENCE} s:\n" + self.transcript())

    async def finish(self):
        """Waits for rpl to end; its exit status."""
        try:
            await asyncio.wait_for(self.process.wait(), PATIENCE)
        except asyncio.TimeoutError:
            self.process.kill()
            await self.process.wait()
            raise Failure("rpl did not end within the time limit:\n" + self.transcript())
        await asyncio.gather(*self._readers)
        return self.process.returncode

    def kill(self):
        if self.process is not None and self.process.returncode is None:
            self.process.kill()

    def transcript(self):
        return "stdout:\n  " + "\n  ".join(self.stdout) + "\nstderr:\n  " + "\n  ".join(self.stderr)


class Client:
    """One connection: commands out, answers in."""

    def __init__(self, reader, writer):
        self.reader = reader
        self.writer = writer

    @classmethod
    async def connect(cls, port):
        reader, writer = await asyncio.wait_for(
            asyncio.open_connection("127.0.0.1", port), PATIENCE
        )
        return cls(reader, writer)

    async def send(self, text):
        self.writer.write(text.encode("latin-1") + b"\r\n")
        await self.writer.drain()

    async def answer(self):
        line = await asyncio.wait_for(self.reader.readline(), PATIENCE)
        check(line.endswith(b"\r\n"), f"an answer without CR-LF: {line!r}")
        return line[:-2].decode("latin-1")

    async def command(self, ident, skill, params=""):
        """Sends one command and waits for its answer: ("done", pose) or ("error", text)."""
        await self.send(f"{ident}:{skill}:{params}")
        line = await self.answer()
        parts = line.split(":", 2)
        check(len(parts) == 3 and parts[0] == str(ident), f"answer {line!r} to command {ident}")
        if parts[1] == "done":
            pose = [float(v) for v in parts[2].split(",")]
            check(len(pose) == 6, f"a pose of 6 numbers: {line!r}")
            return "done", pose
        check(parts[1] == "error", f"answer kind: {line!r}")
        return "error", parts[2]

    async def close(self):
        self.writer.close()
        try:
            await self.writer.wait_closed()
        except ConnectionError:
            pass


# ---------------------------------------------------------------- scenarios


async def joint_moves(rpl, client, rng, count, prefix="", spread=20.0):
    """`count` joint moves; each answered pose is `rpl fk` of the joints sent."""
    sent = []
    for i in range(count):
        joints = random_joints(rng, spread)
        ident = f"{prefix}{i + 1}"
        kind, pose = await client.command(ident, "joints", ",".join(f"{j:g}" for j in joints))
        check(kind == "done", f"command {ident}: {pose}")
        expected = fk(rpl, joints)
        check(same_pose(pose, expected), f"command {ident}: pose {pose}, rpl fk {expected}")
        sent.append(f"{ident}:joints:" + ",".join(f"{j:g}" for j in joints))
    return sent


async def scenario_moves(rpl, work, extra=()):
    """Joint moves checked against rpl fk, straight lines to the poses asked for, an unknown
    skill, bad parameters, a pose out of reach (the server traps the error and goes on);
    then quit. The log the server wrote on its disk holds every command."""
    server = Server(rpl, work, extra=extra)
    await server.start()
    try:
        client = await Client.connect(server.port)
        rng = random.Random(21)
        sent = await joint_moves(rpl, client, rng, 6)
        # Straight lines from a pose away from singularities: where the arm ends is the pose
        # the command asked for.
        base = BASE
        kind, start = await client.command("10", "joints", ",".join(map(str, base)))
        check(kind == "done", f"base pose: {start}")
        sent.append("10:joints:" + ",".join(map(str, base)))
        for k, (dx, dy, dz) in enumerate([(30, 0, 0), (0, -25, 10), (-15, 20, -20)]):
            target = [start[0] + dx, start[1] + dy, start[2] + dz] + start[3:]
            params = ",".join(f"{v:.3f}" for v in target)
            ident = str(11 + k)
            kind, pose = await client.command(ident, "moves", params)
            check(kind == "done", f"moves {ident}: {pose}")
            check(same_pose(pose, target), f"moves {ident}: pose {pose}, asked {target}")
            sent.append(f"{ident}:moves:{params}")
        kind, text = await client.command("20", "fly")
        check(kind == "error" and "unknown skill" in text, f"unknown skill: {text}")
        kind, text = await client.command("21", "joints", "1,2")
        check(kind == "error" and "bad parameters" in text, f"bad parameters: {text}")
        sent.append("21:joints:1,2")
        kind, text = await client.command("22", "moves", "5000,0,0,0,0,0")
        check(kind == "error" and text == "*Location out of range*", f"out of reach: {text}")
        sent.append("22:moves:5000,0,0,0,0,0")
        # After the trapped error the server still moves.
        kind, pose = await client.command("23", "where")
        check(kind == "done", f"where: {pose}")
        sent.append("23:where:")
        kind, _ = await client.command("24", "quit")
        check(kind == "done", "quit")
        sent.append("24:quit:")
        await client.close()
        status = await server.finish()
    finally:
        server.kill()
    check(status == 0, f"rpl exit status {status}:\n" + server.transcript())
    # The unknown skill is logged but not counted as a command.
    check(f"skill server done: {len(sent)} commands" in server.stdout,
          "the server's count:\n" + server.transcript())
    log = (Path(work) / "disk" / "skills.log").read_bytes().decode("latin-1")
    logged = [line for line in log.split("\r\n") if line]
    check(logged == with_unknown(sent), f"the log:\n{log}")
    return server


def with_unknown(sent):
    """The commands in the order the server logged them: 20:fly: after the moves."""
    out = []
    for line in sent:
        if line.startswith("21:"):
            out.append("20:fly:")
        out.append(line)
    return out


async def scenario_disconnect(rpl, work):
    """A client that disconnects in the middle of a command: the server sees the connection
    close (101), drops the half line, and serves the next client."""
    trace = Path(work) / "trace.csv"
    server = Server(rpl, work, extra=["--trace", str(trace)])
    await server.start()
    try:
        first = await Client.connect(server.port)
        first.writer.write(b"1:joints:10,20,")
        await first.writer.drain()
        await server.wait_line(server.stdout, r"client (\d+) connected")
        await first.close()
        await server.wait_line(server.stdout, r"client 1 disconnected")
        second = await Client.connect(server.port)
        await joint_moves(rpl, second, random.Random(5), 2)
        kind, pose = await second.command("9", "quit")
        check(kind == "done", "quit")
        await second.close()
        status = await server.finish()
    finally:
        server.kill()
    check(status == 0, f"rpl exit status {status}:\n" + server.transcript())
    check("skill server done: 3 commands" in server.stdout, server.transcript())
    check_trace(trace, pose)


async def scenario_garbage(rpl, work):
    """A client that sends 1 MB of random bytes: the server answers the lines it can read
    as errors (unknown skills, lines too long) and still answers a real command after it."""
    trace = Path(work) / "trace.csv"
    server = Server(rpl, work, extra=["--trace", str(trace)])
    await server.start()
    try:
        client = await Client.connect(server.port)
        rng = random.Random(1)
        garbage = bytes(rng.getrandbits(8) for _ in range(1 << 20))
        answers = []

        async def read_all():
            while True:
                line = await asyncio.wait_for(client.reader.readline(), PATIENCE)
                if not line:
                    return
                answers.append(line)
                if line.startswith(b"77:done:"):
                    return

        reader = asyncio.ensure_future(read_all())
        for at in range(0, len(garbage), 65536):
            client.writer.write(garbage[at:at + 65536])
            await client.writer.drain()
        client.writer.write(b"\r\n77:where:\r\n")
        await client.writer.drain()
        await asyncio.wait_for(reader, PATIENCE * 4)
        check(answers and answers[-1].startswith(b"77:done:"),
              f"no answer to the real command after the garbage ({len(answers)} answers)")
        check(all(b":error:" in a for a in answers[:-1]),
              f"a garbage line got another answer than an error: {answers[:5]!r}")
        kind, pose = await client.command("78", "quit")
        check(kind == "done", "quit")
        await client.close()
        status = await server.finish()
    finally:
        server.kill()
    check(status == 0, f"rpl exit status {status}:\n" + server.transcript())
    check_trace(trace, pose)


async def scenario_ten(rpl, work):
    """Ten clients at once, each with its own commands: every answer goes to the client that
    asked, with its id and the right pose."""
    trace = Path(work) / "trace.csv"
    server = Server(rpl, work, clients=10, extra=["--trace", str(trace)])
    await server.start()
    try:
        clients = await asyncio.gather(*(Client.connect(server.port) for _ in range(10)))

        async def work_of(k, client):
            await joint_moves(rpl, client, random.Random(100 + k), 2, prefix=f"c{k}-", spread=8)

        await asyncio.wait_for(
            asyncio.gather(*(work_of(k, c) for k, c in enumerate(clients))), PATIENCE * 4
        )
        # An eleventh client is turned away while ten are connected.
        extra = await Client.connect(server.port)
        line = await asyncio.wait_for(extra.reader.read(1), PATIENCE)
        check(line == b"", f"the eleventh client got {line!r}")
        await server.wait_line(server.stderr, r"(refused)")
        kind, pose = await clients[0].command("q", "quit")
        check(kind == "done", "quit")
        for client in clients:
            await client.close()
        status = await server.finish()
    finally:
        server.kill()
    check(status == 0, f"rpl exit status {status}:\n" + server.transcript())
    check("skill server done: 21 commands" in server.stdout, server.transcript())
    check_trace(trace, pose)


async def scenario_port_in_use(rpl, work):
    """The port is taken: FOPEN's status is a V+ error the program reports, and it ends."""
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        server = Server(rpl, work, port=port)
        await server.start(wait_for_port=False)
        try:
            status = await server.finish()
        finally:
            server.kill()
    check(status == 0, f"rpl exit status {status}:\n" + server.transcript())
    check("Error from FOPEN: *Out of network resources*" in server.stdout, server.transcript())


async def scenario_replay(rpl, work):
    """A recorded session replayed without sockets gives the trace of the live run, byte
    for byte: a session with a real client becomes a golden test."""
    work = Path(work)
    (work / "live").mkdir()
    (work / "replay").mkdir()
    record = work / "session.jsonl"
    live_trace = work / "live.csv"
    await scenario_moves(rpl, work / "live",
                         extra=["--record-io", str(record), "--trace", str(live_trace)])
    replay_trace = work / "replay.csv"
    config = work / "live" / "config.v2"
    done = subprocess.run(
        [rpl, "run", str(SERVER), str(config), "--disk", str(work / "replay" / "disk"),
         "--replay-io", str(record), "--trace", str(replay_trace)],
        capture_output=True, text=True, timeout=PATIENCE,
    )
    check(done.returncode == 0, f"the replay failed:\n{done.stdout}\n{done.stderr}")
    check(live_trace.read_bytes() == replay_trace.read_bytes(),
          "the replay's trace differs from the live run's")
    # A replay writes no file and opens no socket.
    check(not (work / "replay" / "disk" / "skills.log").exists(), "the replay wrote the log")
    check("listening" not in done.stderr, f"the replay listened:\n{done.stderr}")


async def scenario_monitor(rpl, work):
    """The server run as a task of the monitor (`rpl repl`, scripted): the client's session,
    then the monitor's STATUS after the program ended (its units detached). The control
    period followed the wall clock while the TCP unit was open: the simulated time STATUS
    reports is no more than the session's wall time."""
    started = asyncio.get_running_loop().time()
    server = Server(rpl, work, monitor=["EXECUTE skill.server", "STATUS"])
    await server.start()
    try:
        client = await Client.connect(server.port)
        await joint_moves(rpl, client, random.Random(8), 3)
        # Idle for a while: a server polling its unit without pacing would run simulated
        # time far ahead of the clock here.
        await asyncio.sleep(1.0)
        kind, _ = await client.command("9", "quit")
        check(kind == "done", "quit")
        await client.close()
        status = await server.finish()
    finally:
        server.kill()
    wall = asyncio.get_running_loop().time() - started
    check(status == 0, f"rpl exit status {status}:\n" + server.transcript())
    check("skill server done: 4 commands" in server.stdout, server.transcript())
    check("Program completed: skill.server" in server.stdout, server.transcript())
    times = [float(m.group(1)) for line in server.stdout
             for m in [re.search(r"^Time: ([0-9.]+) s", line)] if m]
    check(len(times) == 1, "STATUS's time:\n" + server.transcript())
    check(1.0 <= times[0] <= wall, f"simulated {times[0]} s in {wall:.2f} s of wall time")
    check(not any(line.startswith("Logical unit") for line in server.stdout),
          "units left attached after the program ended:\n" + server.transcript())


SCENARIOS = {
    "monitor": scenario_monitor,
    "moves": scenario_moves,
    "disconnect": scenario_disconnect,
    "garbage": scenario_garbage,
    "ten": scenario_ten,
    "port-in-use": scenario_port_in_use,
    "replay": scenario_replay,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rpl", default=os.environ.get("RPL", "rpl"))
    parser.add_argument("scenario", choices=sorted(SCENARIOS))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="rpl-skill-") as work:
        try:
            asyncio.run(SCENARIOS[args.scenario](args.rpl, work))
        except Failure as failure:
            print(f"skill_client {args.scenario}: FAILED: {failure}", file=sys.stderr)
            return 1
    print(f"skill_client {args.scenario}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
