"""A throw-away Debian bookworm root to try firmware/deploy/install.sh in, built once and cached.

`python -m tests.firmware.pi_root` (run by `make pytest`, as root) builds it with debootstrap
(minbase plus what install.sh installs, so the install in it finds its packages there) into
/var/cache/tol, and does nothing when the cached root is current. `RootSession` lays a fresh
overlay over the cached root for one test and runs commands chrooted in it, each in a private
mount namespace, so no mount outlives its command.
"""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

SUITE = "bookworm"
MIRROR = os.environ.get("TOL_DEBIAN_MIRROR", "http://deb.debian.org/debian")
CACHE = Path(os.environ.get("TOL_CACHE", "/var/cache/tol"))
# install.sh's apt packages (python3-venv python3-dev i2c-tools git), the systemd tools it
# and the test use (systemctl, systemd-tmpfiles, systemd-analyze), and TLS roots for pip.
PACKAGES = ("python3-venv", "python3-dev", "i2c-tools", "git", "systemd", "ca-certificates")
STAMP = ".tol-root"
# The host's pip settings the root's pip needs to reach the same package index.
PIP_ENV = (
    "PIP_INDEX_URL",
    "PIP_EXTRA_INDEX_URL",
    "PIP_CERT",
    "PIP_DEFAULT_TIMEOUT",
    "SSL_CERT_FILE",
    "REQUESTS_CA_BUNDLE",
)


def debian_arch() -> str:
    """This machine's Debian architecture name (amd64, arm64)."""
    machine = platform.machine()
    return {"x86_64": "amd64", "aarch64": "arm64"}.get(machine, machine)


def root_path(arch: str) -> Path:
    """Where the cached root of this architecture lives."""
    return CACHE / f"pi-root-{SUITE}-{arch}"


def _stamp_text(arch: str) -> str:
    return f"{SUITE} {arch} {MIRROR} {' '.join(PACKAGES)}\n"


def is_current(arch: str) -> bool:
    """Whether the cached root exists and was built from today's package list."""
    stamp = root_path(arch) / STAMP
    return stamp.is_file() and stamp.read_text() == _stamp_text(arch)


def why_not_usable() -> str | None:
    """Why a root cannot be built or entered here (None: it can)."""
    if os.geteuid() != 0:
        return "needs root (debootstrap, chroot and mounts; CI runs as root)"
    missing = [tool for tool in ("unshare", "chroot", "mount") if shutil.which(tool) is None]
    if missing:
        return f"missing {', '.join(missing)} (util-linux, coreutils)"
    if not is_current(debian_arch()) and shutil.which("debootstrap") is None:
        return "no cached root and no debootstrap: apt-get install debootstrap (make pytest does)"
    return None


def build(arch: str, out: Path = Path("/dev/stderr")) -> Path:
    """The cached root, built first (a few minutes) when missing or out of date."""
    root = root_path(arch)
    if is_current(arch):
        return root
    CACHE.mkdir(parents=True, exist_ok=True)
    partial = Path(tempfile.mkdtemp(prefix=f".{root.name}.", dir=CACHE))
    command = [
        "debootstrap",
        "--variant=minbase",
        f"--arch={arch}",
        f"--include={','.join(PACKAGES)}",
        SUITE,
        str(partial),
        MIRROR,
    ]
    print(f"building {root} ({shlex.join(command)})", file=sys.stderr)
    try:
        with out.open("w") as log:
            subprocess.run(command, check=True, stdout=log, stderr=subprocess.STDOUT)
        # Package lists in the root: install.sh's `apt-get update` then only revalidates them.
        _chroot_plain(partial, ["apt-get", "update", "-qq"])
        (partial / STAMP).write_text(_stamp_text(arch))
        if root.exists():
            shutil.rmtree(root)
        partial.rename(root)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    return root


def _chroot_plain(root: Path, command: Sequence[str]) -> None:
    """Run a command in `root` with /proc and the host's name resolution (while building)."""
    shutil.copyfile("/etc/resolv.conf", root / "etc/resolv.conf")
    script = f"mount -t proc proc {shlex.quote(str(root / 'proc'))} && exec chroot " + shlex.join(
        [str(root), *command]
    )
    subprocess.run(_unshare(script), check=True)


def _unshare(script: str) -> list[str]:
    return ["unshare", "--mount", "--propagation", "private", "--fork", "bash", "-ec", script]


@dataclass(frozen=True)
class RootSession:
    """One test's copy of the cached root: an overlay whose changes land in `folder`/upper."""

    lower: Path
    folder: Path

    @property
    def upper(self) -> Path:
        """The test's changes to the root (files written here show inside)."""
        return self.folder / "upper"

    @property
    def merged(self) -> Path:
        """The root as the commands see it (mounted only while one runs)."""
        return self.folder / "merged"

    @classmethod
    def create(cls, lower: Path, folder: Path) -> RootSession:
        """A fresh session over `lower`; the host's DNS settings copied in."""
        session = cls(lower, folder)
        for name in ("upper", "work", "merged"):
            (folder / name).mkdir(parents=True, exist_ok=True)
        (session.upper / "etc").mkdir(exist_ok=True)
        shutil.copyfile("/etc/resolv.conf", session.upper / "etc/resolv.conf")
        return session

    def put(self, path: str, data: bytes, mode: int = 0o644) -> None:
        """Create a file at `path` (absolute, inside the root)."""
        target = self.upper / path.lstrip("/")
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
        target.chmod(mode)

    def copy_files(self, source: Path, names: Sequence[str], path: str) -> None:
        """Copy files of a host folder (names relative to it) into the root under `path`."""
        target = self.upper / path.lstrip("/")
        for name in names:
            if (source / name).is_file():
                (target / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(source / name, target / name)

    def run(
        self,
        command: Sequence[str],
        *,
        user: str | None = None,
        binds: Mapping[Path, str] | None = None,
        answers: str = "",
        timeout_s: float = 1800.0,
    ) -> subprocess.CompletedProcess[str]:
        """Run `command` chrooted in the root (as `user`, or root) with `answers` as its input.

        `binds` mounts host folders at paths inside; the host's TLS roots and pip settings are
        passed in so pip reaches the same package index as on the host.
        """
        merged = shlex.quote(str(self.merged))
        options = f"lowerdir={self.lower},upperdir={self.upper},workdir={self.folder / 'work'}"
        lines = [
            f"mount -t overlay overlay -o {shlex.quote(options)} {merged}",
            f"mount -t proc proc {merged}/proc",
            f"mount --rbind /dev {merged}/dev",
        ]
        if Path("/etc/ssl/certs").is_dir():  # the host's TLS roots (a proxy's CA included)
            lines.append(f"mount --bind -o ro /etc/ssl/certs {merged}/etc/ssl/certs")
        for host, inside in (binds or {}).items():
            target = f"{merged}/{inside.lstrip('/')}"
            lines.append(f"mkdir -p {shlex.quote(target)}")
            lines.append(f"mount --bind {shlex.quote(str(host))} {shlex.quote(target)}")
        env = ["env", "-i", "PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin", "LANG=C.UTF-8"]
        env += [f"{name}={os.environ[name]}" for name in PIP_ENV if name in os.environ]
        inner = list(command) if user is None else ["runuser", "-u", user, "--", *command]
        lines.append("exec chroot " + shlex.join([str(self.merged), *env, *inner]))
        return subprocess.run(
            _unshare("\n".join(lines)),
            input=answers,
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )


def main(argv: Sequence[str] | None = None) -> int:
    """`python -m tests.firmware.pi_root [--arch ARCH]`: build the cached root if needed."""
    parser = argparse.ArgumentParser(prog="python -m tests.firmware.pi_root", description=__doc__)
    parser.add_argument("--arch", default=debian_arch(), help="Debian architecture (amd64)")
    args = parser.parse_args(argv)
    reason = why_not_usable()
    if reason is not None:
        print(f"cannot build the test root: {reason}", file=sys.stderr)
        return 1
    print(build(args.arch, CACHE / f"debootstrap-{args.arch}.log"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
