"""The teach page on the lab's network: HTTPS with the classroom's certificates, and only its
own student (her token, or her certificate) drives her arm.

A lab of network namespaces (`_netns`): the router, alice's PC, bob's PC, the teacher's PC.
alice's `braco teach --bind 0.0.0.0` is reached from bob's PC as any other PC of the lab
would reach it: Python's `ssl` with the classroom's CA (the page's certificate checked by
the address asked for), and a Chromium started in bob's namespace. A subscriber on the
teacher's PC hears every command alice's arm gets: nothing but the allowed ones.
"""

import base64
import json
import pathlib
import re
import subprocess
import sys
import tempfile
import time

import pytest

from _common import BRACO
from _netns import classroom
from conftest import BROWSER_TESTS, CHROMIUM, CHROMIUM_ARGS, sync_playwright  # noqa: F401

HERE = pathlib.Path(__file__).parent
HOSTS = {"router": "10.79.0.1", "alice": "10.79.0.2", "bob": "10.79.0.3", "teacher": "10.79.0.4"}
ALICE = HOSTS["alice"]
PORT = 8080  # the default: each PC is a namespace of its own
COMMAND = "lab/alice/arm_model/joint1_position_controller/command"
READ_RECORDING = "/rerun.sdk_comms.v1alpha1.MessageProxyService/ReadMessages"


def identity(configs, who):
    """`who`'s certificate and key as files, from their configuration (a browser's or a
    script's client certificate)."""
    text = (configs / f"{who}.json5").read_text()
    files = []
    for key, ext in (("connect_certificate_base64", "crt"), ("connect_private_key_base64", "key")):
        value = re.search(rf'"?{key}"?\s*:\s*"([^"]+)"', text).group(1)
        path = configs / f"{who}.{ext}"
        path.write_bytes(base64.b64decode(value))
        files.append(str(path))
    return files


@pytest.fixture(scope="module")
def lab():
    with classroom("tls", HOSTS, "alice\nbob\n", "--page-host", ALICE, "--page-host", HOSTS["teacher"],
                   "--page-host", "*.lab.example") as lab:
        page = lab.start("alice's page", "alice", "teach", "--config", lab.configs / "alice.json5", "--prefix", "lab/alice",
                         "--bind", "0.0.0.0")
        page.wait_for("Ctrl-C stops.")
        url = page.wait_for("teach: the page is at").split("the page is at ", 1)[1].split()[0]
        # The teacher hears every command alice's arm gets.
        echo = lab.start("echo", "teacher", "topic", "echo", COMMAND, "--json", "--config", lab.configs / "teacher.json5")
        lab.url, lab.token = url, url.split("?token=", 1)[1]
        lab.ids = {who: identity(lab.configs, who) for who in ("alice", "bob", "teacher")}
        lab.echo = echo
        yield lab


def ask(lab, host, *requests):
    """Each request, made from `host`'s PC (see _https_client.py): its answers."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump([{"host": ALICE, "port": PORT, "https": True, "ca": str(lab.configs / "ca.pem"), **r} for r in requests], f)
    r = subprocess.run(lab.net.run_in(host, sys.executable, str(HERE / "_https_client.py"), f.name),
                       capture_output=True, text=True, timeout=300)
    pathlib.Path(f.name).unlink()
    assert r.returncode == 0, r.stderr
    return [json.loads(line) for line in r.stdout.splitlines()]


def joint(value, headers=None, **request):
    return {"method": "POST", "path": "/api/joint", "body": json.dumps({"name": "base_to_00", "position": value}),
            "headers": {"Content-Type": "application/json", **(headers or {})}, **request}


def heard(lab):
    """The commands alice's arm got so far, as the teacher's subscriber printed them."""
    return [json.loads(line)["msg"]["data"] for line in lab.echo.lines if line.startswith("{")]


def test_on_the_lab_network_the_page_is_https_by_the_classroom_certificate_and_plain_http_is_told_where_it_is(lab):
    assert lab.url.startswith(f"https://{ALICE}:{PORT}/?token=") and len(lab.token) == 32, lab.url
    page, plain = ask(lab, "bob", {"path": "/"}, {"path": "/api/robot", "https": False, "headers": {"Authorization": f"token {lab.token}"}})
    # The page's certificate checks against the classroom's CA, by the address asked for.
    assert page["status"] == 200 and "<html" in page["body"].lower(), page
    assert plain["status"] == 400 and f"served over HTTPS only" in plain["body"] and f"https://{ALICE}:{PORT}/" in plain["body"], plain
    # The check is real: without the classroom's CA, the page's certificate is refused.
    other = ask(lab, "bob", {"path": "/", "ca": None})[0]
    assert other["status"] == 0 and "CERTIFICATE_VERIFY_FAILED" in other["error"], other


def test_from_another_pc_only_the_token_or_alices_own_certificate_drives_alices_arm(lab):
    """Every refused request is sent between two allowed ones, once the teacher's subscriber
    hears alice's commands: the subscriber hears the allowed values only."""
    token = {"Authorization": f"token {lab.token}"}
    # Until the teacher's subscriber is routed through the router, a command goes unheard:
    # sent again until one is heard (each try waits 2 s for it).
    deadline = time.monotonic() + 60
    while True:
        assert ask(lab, "bob", joint(0.1, token))[0]["status"] == 200
        try:
            lab.echo.wait_for('"data":0.1', timeout=2)
            break
        except AssertionError:
            assert time.monotonic() < deadline, f"the teacher heard no command in 60 s:\n{lab.echo.output}"
    own = f"https://{ALICE}:{PORT}"
    refused = [
        (joint(0.5), 401, "no token"),
        (joint(0.5, {"Authorization": "token not-the-token"}), 401, "wrong token"),
        (joint(0.5, cert=lab.ids["bob"]), 401, "no token"),  # bob's certificate is not alice's
        (joint(0.5, cert=lab.ids["teacher"]), 401, "no token"),
        (joint(0.5, {**token, "Content-Type": "text/plain"}), 415, "application/json"),
        (joint(0.5, {**token, "Origin": f"http://{ALICE}:{PORT}"}), 403, "another page"),
        (joint(0.5, {**token, "Origin": "https://evil.example"}), 403, "another page"),
        (joint(0.5, {**token, "Host": "attacker.example"}), 403, "is not `attacker.example`"),
        (joint(0.5, token, https=False), 400, "served over HTTPS only"),
    ]
    answers = ask(lab, "bob", *(r for r, _, _ in refused))
    for (request, status, words), got in zip(refused, answers):
        assert got["status"] == status and words in got["body"], (request.get("headers"), request.get("cert"), got)
    # alice's own certificate stands for the token, from her page's own origin.
    assert ask(lab, "bob", joint(-0.25, {"Origin": own}, cert=lab.ids["alice"]))[0]["status"] == 200
    lab.echo.wait_for('"data":-0.25', timeout=60)
    assert set(heard(lab)) == {0.1, -0.25}, heard(lab)


def test_the_3d_views_recording_passes_through_the_page_to_its_token_holder_only(lab):
    grpc = {"method": "POST", "path": READ_RECORDING, "body": "\x00\x00\x00\x00\x00", "stream": True,
            "headers": {"Content-Type": "application/grpc-web+proto", "X-Grpc-Web": "1"}}
    without, with_token, direct = ask(
        lab, "bob", grpc, {**grpc, "headers": {**grpc["headers"], "Cookie": f"braco_token={lab.token}"}},
        {**grpc, "https": False, "port": PORT + 1})
    assert without["status"] == 401, without
    assert with_token["status"] == 200 and with_token["type"] == "application/grpc-web+proto" and with_token["length"] > 0, with_token
    # The recording's own server listens on alice's PC only.
    assert direct["status"] == 0 and "refused" in direct["error"].lower(), direct


@pytest.fixture
def bobs_browser(lab, tmp_path):
    """Chromium on bob's PC (in its namespace), driven by Playwright."""
    if sync_playwright is None or not pathlib.Path(CHROMIUM).exists():
        pytest.skip("Playwright or Debian's chromium is missing (tests/run.sh installs both)")
    wrapper = tmp_path / "chromium-on-bobs-pc"
    wrapper.write_text(f'#!/bin/sh\nexec {" ".join(lab.net.run_in("bob"))} {CHROMIUM} "$@"\n')
    wrapper.chmod(0o755)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(wrapper), args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


def test_the_printed_url_opens_the_page_in_a_browser_on_another_pc_and_drives_the_arm(lab, bobs_browser):
    # The classroom's CA is not installed in this browser: it is told to go on (Python's
    # `ssl` above checks the certificate against it).
    ctx = bobs_browser.new_context(ignore_https_errors=True)
    try:
        pg = ctx.new_page()
        # (Requests go from the page, `fetch`: Playwright's own requests would leave from this PC.)
        status = "async (path) => (await fetch(path)).status"
        pg.goto(f"https://{ALICE}:{PORT}/?viewer=off")
        assert pg.evaluate(status, "api/robot") == 401, "without the token"
        pg.goto(lab.url + "&viewer=off")
        pg.wait_for_function("document.getElementById('status').textContent === 'live'", timeout=60_000)
        assert pg.locator("#namespace").text_content() == "lab/alice/arm_model"
        # The page's own request, with the cookie the URL gave it (Secure, HttpOnly, SameSite=Strict).
        cookie = next(c for c in ctx.cookies() if c["name"] == "braco_token")
        assert cookie["secure"] and cookie["httpOnly"] and cookie["sameSite"] == "Strict", cookie
        r = pg.evaluate("""async () => (await fetch('api/joint', {method: 'POST', headers: {'Content-Type': 'application/json'},
                                         body: JSON.stringify({name: 'base_to_00', position: 0.3})})).status""")
        assert r == 200
        lab.echo.wait_for('"data":0.3', timeout=60)
    finally:
        ctx.close()


def test_the_teachers_list_on_the_lab_network_opens_to_the_teacher_only(lab):
    teacher = lab.start("the teacher's page", "teacher", "teach", "--classroom", lab.configs, "--bind", "0.0.0.0")
    try:
        teacher.wait_for("Ctrl-C stops.")
        token = teacher.wait_for("teach: the page is at").split("?token=", 1)[1].split()[0]
        at = {"host": HOSTS["teacher"], "path": "/api/arms"}
        by_cert, by_alice, by_token, none = ask(lab, "bob", {**at, "cert": lab.ids["teacher"]}, {**at, "cert": lab.ids["alice"]},
                                                {**at, "headers": {"Authorization": f"token {token}"}}, at)
        assert by_cert["status"] == 200 and "lab/alice/arm_model" in by_cert["body"], by_cert
        assert by_token["status"] == 200, by_token
        assert by_alice["status"] == 401 and none["status"] == 401, (by_alice, none)
    finally:
        lab.stop("the teacher's page")


def test_a_page_on_the_lab_network_without_the_classroom_certificates_is_refused_before_it_starts_saying_how(tmp_path):
    (tmp_path / "roster.txt").write_text("alice\n")

    def teach(*args):
        # (--port 0 and no multicast: were the check to pass, nothing would reach the network.)
        r = subprocess.run([BRACO, "teach", "--bind", "0.0.0.0", "--port", "0", "--no-multicast", *map(str, args)],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode != 0, r.stdout
        return r.stderr

    said = teach()
    assert "HTTPS with the classroom's certificates only" in said and "--page-host" in said and "--bind 127.0.0.1" in said, said
    for flags, words in ((["--plain"], "holds no certificate"), ([], "good for a client only")):
        out = tmp_path / ("plain" if flags else "tls")
        r = subprocess.run([BRACO, "classroom", "init", "--roster", tmp_path / "roster.txt", "--out", out, *flags], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        said = teach("--config", out / "alice.json5")
        assert words in said and "--page-host" in said and "alice.json5" in said, said
