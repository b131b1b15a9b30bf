"""`python -m arena serve`: the HTTP API and dashboard, the 2016 TCP protocol, the camera;
`python -m arena keys`: the arena's public key."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from dataclasses import replace
from pathlib import Path
from types import FrameType
from typing import Any

from arena.server.authority import ArenaAuthority
from arena.server.config import TIME_SOURCES, CameraConfig, ConfigError, ServerConfig, load_config
from arena.server.store import StoreError
from firmware.credentials import CredentialError

log = logging.getLogger("arena.serve")


def register(subparsers: Any) -> None:
    """Add the `serve` and `keys` commands to the arena's argument parser."""
    serve = subparsers.add_parser(
        "serve",
        help="run the tracking and fitness server (HTTP API, dashboard, 2016 TCP protocol)",
        description="Run the arena server. With no config it uses embedded defaults: "
        "store in ./arena-data, HTTP on 8080, no 2016 TCP protocol, no camera.",
    )
    serve.add_argument("--config", type=Path, help="arena.toml (keys, arena size, camera, ...)")
    serve.add_argument("--port", type=int, help="HTTP port (default 8080)")
    serve.add_argument("--host", help="address to listen on (default 0.0.0.0)")
    serve.add_argument("--data", type=Path, help="data folder of the store (default ./arena-data)")
    serve.add_argument(
        "--legacy-port",
        type=int,
        help="serve the 2016 TCP protocol on this port (the 2016 robots used 7890; default off; "
        "0 = off)",
    )
    serve.add_argument("--camera", help="camera source (device index, URL, video or folder)")
    serve.add_argument("--calibration", type=Path, help="calibration file for --camera")
    serve.add_argument(
        "--time-source",
        choices=TIME_SOURCES,
        help="the trails' clock: wall (live camera, default) or fixes (the newest fix's time: "
        "recordings, replays, the twin)",
    )
    serve.set_defaults(run=run_serve)
    keys = subparsers.add_parser(
        "keys",
        help="print the arena's public key (robots pin it as arena_public_key)",
        description="Print the public key of the arena's signing key (DATA/arena-signing.key, "
        "made here if missing), which robots pin as arena_public_key in robot.toml.",
    )
    keys.add_argument("--config", type=Path, help="arena.toml (for its data folder)")
    keys.add_argument("--data", type=Path, help="data folder (default ./arena-data)")
    keys.set_defaults(run=run_keys)


def run_keys(args: argparse.Namespace) -> int:
    """Print the arena's public key."""
    try:
        config = _file_config(args).with_overrides(data_dir=args.data)
        authority = ArenaAuthority.in_folder(config.data_dir, config.certificate_hours)
    except (ConfigError, CredentialError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f'arena_public_key = "{authority.public_hex}"')
    return 0


def _file_config(args: argparse.Namespace) -> ServerConfig:
    """--config's arena.toml, or the embedded defaults."""
    return load_config(args.config) if args.config else ServerConfig()


def _config(args: argparse.Namespace) -> ServerConfig:
    config = _file_config(args).with_overrides(port=args.port, data_dir=args.data, host=args.host)
    for name, port in (("--port", config.port), ("--legacy-port", args.legacy_port)):
        if port is not None and not 0 <= port <= 65535:
            raise ConfigError(f"{name}: must be a port number 0..65535, got {port}")
    if args.legacy_port is not None:
        config = replace(config, legacy_port=args.legacy_port or None)
    if args.time_source is not None:
        config = replace(config, time_source=args.time_source)
    if args.camera is not None:
        if args.calibration is None:
            raise ConfigError("--camera needs --calibration")
        config = replace(config, camera=CameraConfig(args.camera, args.calibration))
    return config


def _terminate(signum: int, frame: FrameType | None) -> None:
    raise SystemExit(0)


def run_serve(args: argparse.Namespace) -> int:
    """Serve until interrupted (Ctrl-C or SIGTERM); the store is flushed on the way out."""
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s")
    try:
        config = _config(args)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from arena.runner import ArenaServer, ServeError

    try:
        server = ArenaServer(config)
    except (StoreError, ServeError, CredentialError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    signal.signal(signal.SIGTERM, _terminate)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
        log.info("stopped; store flushed to %s", config.data_dir)
    return 0
