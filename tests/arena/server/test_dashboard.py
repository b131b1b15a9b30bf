"""The dashboard in a real headless chromium: robots appear and move, the map's scale and
mating area, a robot's fitness per window, the offspring and the kill switch."""

from __future__ import annotations

import json
import math
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from arena.mating.api import MATING_EXTENSION
from arena.runner import ArenaServer
from arena.server.config import ArenaGeometry
from tests.arena.cdp_pipe import CHROMIUM, Browser
from tests.arena.mating_helpers import Signed, genome_json, mating_config, offer, signed
from tests.arena.server_fixtures import ADMIN, ROBOT3, TRACKER, AsRobot, fertile, fix
from tests.waiting import SAFETY_TIMEOUT_S

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="needs Debian's chromium (make test installs it)"
)

ServerFactory = Callable[..., ArenaServer]


@pytest.fixture
def make_server(tmp_path: Path) -> Iterator[ServerFactory]:
    """Start arena servers with mating_config(**changes); all are closed at the end."""
    running: list[tuple[ArenaServer, Any]] = []

    def start(**changes: Any) -> ArenaServer:
        config = mating_config(tmp_path / f"data{len(running)}", **changes)
        server = ArenaServer(config)
        running.append((server, server.serve_in_thread()))
        return server

    yield start
    for server, thread in running:
        server.close()
        thread.join(5)


@pytest.fixture
def server(make_server: ServerFactory) -> ArenaServer:
    return make_server(time_source="wall")


@pytest.fixture
def browser(tmp_path: Path) -> Iterator[Browser]:
    browser = Browser(tmp_path / "profile")
    yield browser
    browser.close()


def api(
    server: ArenaServer, method: str, path: str, body: Any, key: dict[str, str] | AsRobot
) -> Any:
    """One request with a key header or signed as a robot (a Signed offer: as it was signed)."""
    if isinstance(body, Signed):
        data: bytes | None = body.data
        headers = body.headers
    else:
        data = None if body is None else json.dumps(body).encode()
        headers = key.headers(method, path, data or b"") if isinstance(key, AsRobot) else key
    request = urllib.request.Request(
        f"http://127.0.0.1:{server.port}{path}",
        data=data,
        method=method,
        headers={"Content-Type": "application/json", **headers},
    )
    with urllib.request.urlopen(request, timeout=SAFETY_TIMEOUT_S) as response:
        return json.load(response)


def get(server: ArenaServer, path: str) -> Any:
    return api(server, "GET", path, None, {})


def robot_attr(marker: int, name: str) -> str:
    return (
        f"(document.querySelector('g.robot[data-marker=\"{marker}\"]') || "
        f"{{getAttribute: () => null}}).getAttribute('{name}')"
    )


def test_robots_pushed_through_the_api_appear_with_names_and_move(
    server: ArenaServer, browser: Browser
) -> None:
    now = time.time()
    api(server, "PUT", "/api/robots/11", {"name": "babyA"}, ADMIN)
    fixes = [fix(3, 0.5, 0.5, now, 0.0), fix(11, 2.0, 1.5, now, 1.57)]
    api(server, "POST", "/api/tracking/fixes", {"fixes": fixes}, TRACKER)
    api(server, "POST", "/api/robots/3/state", {"state": "fertile"}, ROBOT3)

    browser.open(f"http://127.0.0.1:{server.port}/")
    browser.wait_for("document.querySelectorAll('g.robot').length === 2")
    assert browser.evaluate(robot_attr(3, "data-name")) == "spider9"
    assert browser.evaluate(robot_attr(11, "data-name")) == "babyA"
    assert browser.evaluate(robot_attr(3, "data-state")) == "fertile"
    labels = browser.evaluate(
        "[...document.querySelectorAll('g.robot text')].map(t => t.textContent)"
    )
    assert labels == ["3 spider9", "11 babyA"]
    assert "fertile" in browser.evaluate("document.querySelector('#robots tbody').textContent")
    assert browser.evaluate("document.querySelector('circle.state-fertile') !== null")
    assert browser.evaluate("document.getElementById('mating-corner') !== null")
    assert float(browser.evaluate(robot_attr(3, "data-x"))) == pytest.approx(0.5)

    moving = [fix(3, 0.5 + 0.02 * i, 0.5, now + 0.1 * i, 0.0) for i in range(1, 41)]
    api(server, "POST", "/api/tracking/fixes", {"fixes": moving}, TRACKER)
    browser.wait_for(f"parseFloat({robot_attr(3, 'data-x')}) > 1.2")
    browser.wait_for(
        "(document.querySelector('polyline.trail[data-marker=\"3\"]') || {points: []})"
        ".points.length > 5"
    )
    polls = int(browser.evaluate("document.getElementById('status').dataset.polls"))
    assert polls >= 2


MAP_GEOMETRY = """(() => {
  const box = (el) => { const r = el.getBoundingClientRect(); return [r.left, r.top, r.width]; };
  const floor = document.getElementById('floor-rect');
  const disc = document.getElementById('mating-corner');
  const points = [];
  for (let i = 0; i < disc.points.numberOfItems; i++) {
    const p = disc.points.getItem(i);
    points.push([p.x, p.y]);
  }
  return {
    floor: [floor.x.baseVal.value, floor.y.baseVal.value,
            floor.width.baseVal.value, floor.height.baseVal.value],
    points: points,
    disc: {x: disc.dataset.x, y: disc.dataset.y, radius: disc.dataset.radius},
    metres: document.getElementById('scale-bar').dataset.metres,
    bar_px: box(document.querySelector('#scale-bar .scale-line'))[2],
    floor_px: box(floor)[2],
  };
})()"""


def floor_metres(geometry: dict[str, Any], arena: ArenaGeometry) -> list[tuple[float, float]]:
    """The drawn mating area's points in floor metres (y up), from the floor rectangle."""
    left, top, width, height = geometry["floor"]
    return [
        ((px - left) / width * arena.size_x, (top + height - py) / height * arena.size_y)
        for px, py in geometry["points"]
    ]


def test_the_map_has_a_true_scale_bar_and_the_configured_mating_area_inside_the_walls(
    make_server: ServerFactory, browser: Browser
) -> None:
    # A mating area in the far-left corner, unlike the default: the page must draw the config's.
    arena = ArenaGeometry(size_x=2.5, size_y=2.0, mating_x=0.2, mating_y=1.9, mating_radius=0.6)
    server = make_server(arena=arena)
    assert get(server, "/api/arena") == {
        "size_x": 2.5,
        "size_y": 2.0,
        "mating_area": {"x": 0.2, "y": 1.9, "radius": 0.6},
    }
    browser.open(f"http://127.0.0.1:{server.port}/")
    widths = []
    for width in (700, 1400):
        browser.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": 900, "deviceScaleFactor": 1, "mobile": False},
        )
        browser.wait_for(f"window.innerWidth === {width}")
        browser.wait_for("document.getElementById('scale-bar') !== null")
        geometry = browser.evaluate(MAP_GEOMETRY)
        metres = float(geometry["metres"])
        assert metres == 1.0
        px_per_m = geometry["floor_px"] / arena.size_x
        assert geometry["bar_px"] / px_per_m == pytest.approx(metres, rel=0.01)
        widths.append(geometry["floor_px"])
    assert widths[1] > widths[0] * 1.3  # the map was drawn at two sizes

    disc = {k: float(v) for k, v in geometry["disc"].items()}
    assert disc == {"x": 0.2, "y": 1.9, "radius": 0.6}
    points = floor_metres(geometry, arena)
    assert len(points) > 50
    for x, y in points:  # inside the walls, and inside the disc
        assert -1e-6 <= x <= arena.size_x + 1e-6 and -1e-6 <= y <= arena.size_y + 1e-6
        assert math.hypot(x - 0.2, y - 1.9) <= 0.6 + 1e-3
    assert max(math.hypot(x - 0.2, y - 1.9) for x, y in points) == pytest.approx(0.6, abs=1e-3)
    assert min(x for x, _ in points) == pytest.approx(0.0, abs=1e-6)  # cut by the left wall
    assert max(y for _, y in points) == pytest.approx(2.0, abs=1e-6)  # and by the top one
    assert max(x for x, _ in points) == pytest.approx(0.8, abs=1e-3)


def test_a_robots_fitness_per_window_is_shown_when_it_is_selected(
    make_server: ServerFactory, browser: Browser
) -> None:
    server = make_server()  # time from the fixes: the windows' numbers do not depend on timing
    api(server, "POST", "/api/tracking/fixes", {"fixes": [fix(3, 0.5, 0.5, 100.0)]}, TRACKER)
    api(server, "POST", "/api/tracking/3/start", None, ROBOT3)  # closes window 1 at t = 100
    walk = [fix(3, 0.5 + 0.01 * i, 0.5, 100.0 + 0.1 * i) for i in range(1, 31)]
    api(server, "POST", "/api/tracking/fixes", {"fixes": walk}, TRACKER)
    still = [fix(3, 0.8, 0.5, 103.0 + 0.1 * i) for i in range(1, 6)]
    api(server, "POST", "/api/tracking/fixes", {"fixes": still}, TRACKER)
    api(server, "POST", "/api/tracking/3/start", None, ROBOT3)  # window 2: 0.3 m in 3.5 s
    jump = [fix(3, 2.5, 1.5, 103.5 + 0.01 * i) for i in range(1, 31)]
    api(server, "POST", "/api/tracking/fixes", {"fixes": jump}, TRACKER)
    api(server, "POST", "/api/tracking/3/start", None, ROBOT3)  # window 3: a tracking jump
    api(server, "POST", "/api/tracking/fixes", {"fixes": [fix(11, 1.0, 1.0, 103.9)]}, TRACKER)

    browser.open(f"http://127.0.0.1:{server.port}/")
    browser.wait_for("document.querySelector('#robots tbody tr[data-marker=\"3\"]') !== null")
    assert "click a robot" in browser.evaluate(
        "document.getElementById('evaluations-note').textContent"
    )
    browser.evaluate("document.querySelector('#robots tbody tr[data-marker=\"3\"]').click()")
    browser.wait_for("document.querySelectorAll('#evaluations-chart rect.bar').length === 4")
    assert browser.evaluate("document.getElementById('evaluations-robot').textContent") == (
        "3 spider9"
    )
    bars = browser.evaluate(
        "[...document.querySelectorAll('#evaluations-chart rect.bar')]"
        ".map(b => [b.dataset.index, b.getAttribute('class')])"
    )
    assert bars == [["1", "bar valid"], ["2", "bar valid"], ["3", "bar invalid"], ["4", "bar open"]]
    rows = browser.evaluate(
        "[...document.querySelectorAll('#evaluations-table tbody tr')]"
        ".map(r => [...r.children].map(c => c.textContent))"
    )
    assert [r[0] for r in rows] == ["4 (open)", "3", "2", "1"]  # newest first
    assert rows[2][1:3] == ["3.5", "0.300"] and rows[2][-1] == "yes"
    assert rows[1][-1].startswith("no: ") and "tracking jump" in rows[1][-1]

    api(server, "POST", "/api/tracking/3/start", None, ROBOT3)  # the view follows new windows
    browser.wait_for("document.querySelectorAll('#evaluations-chart rect.bar').length === 5")

    browser.wait_for("document.querySelector('g.robot[data-marker=\"11\"]') !== null")
    browser.evaluate(
        "document.querySelector('g.robot[data-marker=\"11\"] circle')"
        ".dispatchEvent(new MouseEvent('click', {bubbles: true}))"
    )
    browser.wait_for("document.getElementById('evaluations-robot').textContent === '11'")
    browser.wait_for("document.querySelectorAll('#evaluations-chart rect.bar').length === 1")


def make_a_child(server: ArenaServer) -> dict[str, Any]:
    """Post both halves of pairs until one gives a child; its summary from /api/offspring."""
    fertile(server.service)
    for i in range(8):
        pair = f"3-5-{i:016x}"
        halves = [
            offer(3, 5, genome_json("spider9"), pair),
            offer(5, 3, genome_json("gecko7"), pair),
        ]
        for half in halves:
            answer = api(server, "POST", "/api/mating/offers", signed(half), {})
        if answer["status"] == "born":
            children = get(server, "/api/offspring")["offspring"]
            found: dict[str, Any] = next(c for c in children if c["id"] == answer["offspring"])
            return found
    raise AssertionError("no child was born from 8 pairs")


def test_offspring_are_listed_with_their_genome_and_build_pack(
    make_server: ServerFactory, browser: Browser
) -> None:
    server = make_server()
    browser.open(f"http://127.0.0.1:{server.port}/")
    browser.wait_for("document.getElementById('reproduction-state')?.dataset.running === 'true'")
    assert browser.evaluate("document.getElementById('offspring-empty').hidden") is False
    child = make_a_child(server)  # while the page is open: the list follows
    row = f'#offspring tbody tr[data-id="{child["id"]}"]'
    browser.wait_for(f"document.querySelector('{row}') !== null")
    assert browser.evaluate("document.getElementById('offspring-empty').hidden") is True
    cells = browser.evaluate(f"[...document.querySelector('{row}').children].map(c => c.innerText)")
    assert cells[:5] == [str(child["id"]), child["name"], "3 × 5", "1", str(child["parts"])]

    links = browser.evaluate(
        f"[...document.querySelectorAll('{row} a')].map(a => [a.className, a.href])"
    )
    base = f"http://127.0.0.1:{server.port}/api/offspring/{child['id']}"
    assert links == [["genome-link", base + "/genome.json"], ["build-link", base + "/build.zip"]]
    browser.evaluate(f"document.querySelector('{row} details').open = true")
    text = browser.wait_for(f"document.querySelector('{row} pre').textContent")
    genome = get(server, f"/api/offspring/{child['id']}")["genome"]
    assert json.loads(text) == genome  # exactly: the lineage's 64-bit seed too
    browser.evaluate(
        f"fetch(document.querySelector('{row} a.build-link').href).then(r => "
        "{ window.buildPack = r.status + ' ' + r.headers.get('content-type'); })"
    )
    assert browser.wait_for("window.buildPack") == "200 application/zip"


def test_the_kill_switch_needs_the_admin_key_and_shows_the_state(
    make_server: ServerFactory, browser: Browser
) -> None:
    server = make_server()
    browser.open(f"http://127.0.0.1:{server.port}/")
    state = "document.getElementById('reproduction-state')"
    message = "document.getElementById('reproduction-message')"
    browser.wait_for(f"{state}?.dataset.running === 'true'")
    browser.wait_for("!document.getElementById('stop-reproduction').disabled")

    def press(key: str, button: str) -> None:
        browser.evaluate(f"{message}.textContent = ''")
        browser.evaluate(f"document.getElementById('admin-key').value = {json.dumps(key)}")
        browser.evaluate(f"document.getElementById('{button}-reproduction').click()")
        browser.wait_for(f"{message}.textContent !== ''")

    press("", "stop")
    assert "enter the admin key" in browser.evaluate(f"{message}.textContent")
    press("not-the-admin-key", "stop")
    assert "wrong admin key (403" in browser.evaluate(f"{message}.textContent")
    assert browser.evaluate(f"{message}.className") == "error"
    assert get(server, "/api/reproduction")["running"] is True
    press(TRACKER["X-Arena-Key"], "stop")  # the tracker's key is not the admin key either
    assert "wrong admin key (403" in browser.evaluate(f"{message}.textContent")

    press(ADMIN["X-Arena-Key"], "stop")
    assert browser.evaluate(f"{message}.textContent") == "reproduction stopped"
    assert browser.evaluate(f"{state}.dataset.running") == "false"
    assert "stopped" in browser.evaluate(f"{state}.textContent")
    assert get(server, "/api/reproduction")["running"] is False
    press(ADMIN["X-Arena-Key"], "start")
    assert browser.evaluate(f"{message}.textContent").startswith("reproduction started")
    assert browser.evaluate(f"{state}.dataset.running") == "true"
    assert get(server, "/api/reproduction")["running"] is True

    # The key stays in the password field: not in the URL, the storage or a cookie.
    kept = browser.evaluate(
        "[location.href, sessionStorage.length, localStorage.length, document.cookie]"
    )
    assert kept == [f"http://127.0.0.1:{server.port}/", 0, 0, ""]
    assert browser.evaluate("document.getElementById('admin-key').type") == "password"


def test_without_a_mating_server_the_controls_say_so(
    make_server: ServerFactory, browser: Browser
) -> None:
    server = make_server()
    assert server.mating is not None
    server.mating.close()
    server.app.extensions[MATING_EXTENSION] = None  # no mating server: 409
    with pytest.raises(urllib.error.HTTPError):
        get(server, "/api/offspring")
    browser.open(f"http://127.0.0.1:{server.port}/")
    browser.wait_for(
        "document.getElementById('reproduction-state')?.textContent === 'mating server not running'"
    )
    assert browser.evaluate("document.getElementById('stop-reproduction').disabled") is True
