#!/usr/bin/env python3
"""Static checks of docker/: every file and path that docker/Dockerfile, docker/compose.yml and
docker/nginx.conf name exists in the repository and they agree with each other and with the
server. No Docker engine needed (none runs on CI machines); Python 3 standard library only.

  - Dockerfile: every COPY source of the build context exists and is not excluded by
    docker/Dockerfile.dockerignore; every `COPY --from=build` source is either a file of the
    repository copied into the build stage, a package of web_client/package.json "dependencies"
    (installed by `npm ci`), or an executable of the CMake release preset's binary directory
    that the build stage builds; scripts run by RUN exist and are executable; CMake presets
    named exist; the HEALTHCHECK command is a file copied into the image; EXPOSE matches the
    --port/--ws-port of CMD; every CMD flag is a tensepose-server flag.
  - The UI in the image: every file web_client/index.html loads (import map, style, script),
    the three.js addons the UI imports and the Draco decoder directory are copied.
  - compose.yml: every relative path exists; build context and Dockerfile exist; the server
    command's flags exist; --public-stream-url points at the proxy's published port.
  - nginx.conf: upstreams name the compose service and the server's ports; the WebSocket
    location matches the protocol's stream path; it includes the edge limits
    (nginx-limits.conf at http level, nginx-limits-server.conf in the server) as compose mounts
    them, and every zone the server part uses is defined by the http part.
  - The cluster (compose profile "cluster", nginx-cluster.conf): check_cluster.py.

Usage: tests/docker/check_static.py [REPO_ROOT]
"""
import fnmatch
import json
import os
import re
import shlex
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_cluster  # noqa: E402 (the cluster part, beside this script)

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(__file__), "..", ".."))
DOCKER = os.path.join(ROOT, "docker")
VERBOSE = bool(os.environ.get("TENSEPOSE_VERBOSE"))
failures = []
checks = 0


def check(ok, what):
    global checks
    checks += 1
    if not ok:
        failures.append(what)
        print(f"FAIL  {what}")
    elif VERBOSE:
        print(f"ok    {what}")
    return ok


def read(rel):
    with open(os.path.join(ROOT, rel), encoding="utf-8") as f:
        return f.read()


def exists(rel):
    return os.path.exists(os.path.join(ROOT, rel))


# ---- the server's flags, from its source (the binary may not be built) -----------------------
SERVER_FLAGS = set(re.findall(r'\{"([a-z][a-z0-9-]*)",', read("server/app/src/server_options.cpp")))
check({"host", "port", "ws-port", "data", "web", "public-stream-url"} <= SERVER_FLAGS,
      f"server_options.cpp flags parsed ({sorted(SERVER_FLAGS)})")


def flag_values(args):
    """{'port': '8080', ...} from a list of '--flag', 'value' pairs; checks the flags exist."""
    values = {}
    i = 0
    while i < len(args):
        a = args[i]
        if check(a.startswith("--") and i + 1 < len(args), f"flag pair at {args[i:i + 2]}"):
            name = a[2:]
            check(name in SERVER_FLAGS, f"--{name} is a tensepose-server flag")
            values[name] = args[i + 1]
        i += 2
    return values


# ---- CMake: presets and executables --------------------------------------------------------
presets = json.loads(read("CMakePresets.json"))
configure_presets = {p["name"]: p for p in presets["configurePresets"]}
build_presets = {p["name"] for p in presets["buildPresets"]}


def binary_dir(name):
    p = configure_presets[name]
    while "binaryDir" not in p and "inherits" in p:
        p = configure_presets[p["inherits"] if isinstance(p["inherits"], str) else p["inherits"][0]]
    return p["binaryDir"].replace("${sourceDir}/", "")


executables = set()
for dirpath, dirnames, files in os.walk(ROOT, followlinks=True):
    dirnames[:] = [d for d in dirnames if not d.startswith((".", "build")) and d != "node_modules"
                   and d not in ("web_client", "test-artifacts")]
    if "CMakeLists.txt" in files:
        with open(os.path.join(dirpath, "CMakeLists.txt"), encoding="utf-8") as f:
            executables |= set(re.findall(r"add_executable\(\s*([\w-]+)", f.read()))

# ---- Dockerfile ---------------------------------------------------------------------------
ignore_patterns = []
if check(exists("docker/Dockerfile.dockerignore"), "docker/Dockerfile.dockerignore exists"):
    ignore_patterns = [l.strip() for l in read("docker/Dockerfile.dockerignore").splitlines()
                       if l.strip() and not l.strip().startswith("#")]


def ignored(rel):
    parts = rel.strip("/").split("/")
    for i in range(1, len(parts) + 1):
        prefix = "/".join(parts[:i])
        for pat in ignore_patterns:
            pat = pat.strip("/")
            if fnmatch.fnmatch(prefix, pat) or (pat.startswith("**/") and
                                                fnmatch.fnmatch(parts[i - 1], pat[3:])):
                return pat
    return None


def logical_lines(text):
    out, cur = [], ""
    for line in text.splitlines():
        s = line.strip()
        if not cur and (not s or s.startswith("#")):
            continue
        if s.endswith("\\"):
            cur += s[:-1] + " "
        else:
            out.append(cur + s)
            cur = ""
    return out


stages = []  # dicts: name, base, workdir, copies [(srcs, dest, from)], runs, other
for line in logical_lines(read("docker/Dockerfile")):
    instr, _, rest = line.partition(" ")
    instr = instr.upper()
    if instr == "FROM":
        words = rest.split()
        stages.append({"name": words[2] if len(words) > 2 and words[1].upper() == "AS" else None,
                       "base": words[0], "workdir": "/", "copies": [], "runs": [], "lines": []})
        continue
    st = stages[-1]
    st["lines"].append((instr, rest))
    if instr == "WORKDIR":
        st["workdir"] = os.path.join(st["workdir"], rest.strip())
    elif instr in ("COPY", "ADD"):
        words = shlex.split(rest)
        flags = [w for w in words if w.startswith("--")]
        paths = [w for w in words if not w.startswith("--")]
        src_stage = next((f.split("=", 1)[1] for f in flags if f.startswith("--from=")), None)
        dest = paths[-1]
        if not dest.startswith("/"):
            dest = os.path.join(st["workdir"], dest)
        st["copies"].append((paths[:-1], dest, src_stage))
    elif instr == "RUN":
        st["runs"].append(rest)

check(len(stages) >= 2, "Dockerfile is multi-stage")
by_name = {s["name"]: s for s in stages if s["name"]}
build, runtime = stages[0], stages[-1]
check(build["base"] == "debian:12", f"build stage on debian:12 ({build['base']})")
check(runtime["base"] == "debian:12-slim", f"runtime stage on debian:12-slim ({runtime['base']})")


def resolve(stage, path):
    """The repository path that the image path `path` of `stage` comes from, following COPY
    (and COPY --from into earlier stages) with Docker's semantics: a directory's contents go
    into the destination; a file goes into dest/ when dest ends with / or there are several
    sources. Later COPY instructions win. None when no COPY provides it or the repository
    lacks it."""
    for srcs, dest, frm in reversed(stage["copies"]):
        for s in srcs:
            if frm:
                src_stage = by_name.get(frm)
                origin = resolve(src_stage, s) if src_stage and src_stage is not stage else None
            else:
                origin = os.path.normpath(s)
            if origin is None or not exists(origin):
                continue
            if os.path.isdir(os.path.join(ROOT, origin)):
                base = dest
            elif dest.endswith("/") or len(srcs) > 1:
                base = os.path.join(dest, os.path.basename(s))
            else:
                base = dest
            base = base.rstrip("/") or "/"
            if path == base or path.startswith(base + "/"):
                rel = os.path.relpath(path, base)
                candidate = os.path.normpath(os.path.join(origin, rel))
                if exists(candidate):
                    return candidate
    return None


def image_has(stage, path):
    return resolve(stage, path) is not None


# COPY sources from the build context.
for st in stages:
    for srcs, dest, frm in st["copies"]:
        if frm:
            continue
        for s in srcs:
            if check(exists(s), f"COPY source {s} exists"):
                pat = ignored(s)
                check(pat is None, f"COPY source {s} is not excluded by Dockerfile.dockerignore ({pat})")

# RUN: scripts and presets.
script_re = re.compile(r"(?:^|[\s;&|(])((?:\.{0,2}/)?[\w.-]+(?:/[\w.-]+)*\.sh)\b")
for st in stages:
    for run in st["runs"]:
        for script in script_re.findall(run):
            image_path = script if script.startswith("/") else os.path.join(st["workdir"], script)
            src = resolve(st, os.path.normpath(image_path))
            if check(src is not None, f"RUN script {script} is copied into the stage from the repository"):
                check(os.access(os.path.join(ROOT, src), os.X_OK), f"{src} is executable")
        for preset in re.findall(r"--preset\s+([\w-]+)", run):
            check(preset in configure_presets and preset in build_presets,
                  f"CMake preset {preset} exists (configure and build)")
        for target in re.findall(r"--target\s+((?:[\w-]+\s*)+)", run):
            for t in target.split():
                check(t in executables, f"CMake target {t} is an executable")


def runs_install(stage, runtime_only):
    for r in stage["runs"]:
        for m in re.finditer(r"(\S*install-deps\.sh)(\s+--runtime)?", r):
            image_path = m.group(1) if m.group(1).startswith("/") else os.path.join(stage["workdir"], m.group(1))
            if resolve(stage, os.path.normpath(image_path)) == ".ci/install-deps.sh" and \
                    bool(m.group(2)) == runtime_only:
                return True
    return False


check(runs_install(build, False), "build stage runs .ci/install-deps.sh (everything)")
check(runs_install(runtime, True), "runtime stage runs .ci/install-deps.sh --runtime")
check(not any(re.search(r"apt-get\s+install", r) for st in stages for r in st["runs"]),
      "no apt-get install outside .ci/install-deps.sh")
release_presets = {m for r in build["runs"] for m in re.findall(r"cmake\s+--preset\s+([\w-]+)", r)}
check(release_presets == {"release"}, f"build stage configures the release preset ({release_presets})")

# COPY --from=build: built executables, npm packages, repository files.
built_targets = set()
for run in build["runs"]:
    for target in re.findall(r"--target\s+((?:[\w-]+\s*)+)", run):
        built_targets |= set(target.split())
release_bin = os.path.join(build["workdir"], binary_dir("release"), "bin")
deps = json.loads(read("web_client/package.json")).get("dependencies", {})
for st in stages:
    for srcs, dest, frm in st["copies"]:
        if not frm:
            continue
        check(frm in by_name and by_name[frm] is not st, f"COPY --from={frm} names an earlier stage")
        src_stage = by_name.get(frm, build)
        for s in srcs:
            if s.startswith(release_bin + "/"):
                name = os.path.relpath(s, release_bin)
                check(name in executables and name in built_targets,
                      f"{s}: executable {name} is built by the build stage (release preset)")
                continue
            m = re.search(r"/node_modules/(@[^/]+/[^/]+|[^/]+)(/.*)?$", s)
            if m:
                check(m.group(1) in deps, f"{s}: {m.group(1)} is a runtime dependency in package.json")
                lock = re.sub(r"/node_modules/.*", "/package-lock.json", s)
                check(image_has(src_stage, lock), f"{s}: {lock} (for npm ci) is in stage {frm}")
            check(image_has(src_stage, s), f"{s} is in stage {frm} (from the repository / npm ci)")

# The final stage: user, volume, healthcheck, ports, command.
lines = runtime["lines"]
user = [r for i, r in lines if i == "USER"]
check(user and user[-1].strip() not in ("root", "0"), f"runs as a non-root user ({user})")
volumes = " ".join(r for i, r in lines if i == "VOLUME")
check("/data" in volumes, "VOLUME /data")
health = [r for i, r in lines if i == "HEALTHCHECK"]
if check(len(health) == 1, "one HEALTHCHECK"):
    m = re.search(r"CMD\s+(\[.*\])", health[0])
    if check(m is not None, "HEALTHCHECK CMD in exec form"):
        cmd = json.loads(m.group(1))
        path = cmd[0] if cmd[0].startswith("/") else f"/usr/local/bin/{cmd[0]}"
        script = resolve(runtime, path)
        if check(script is not None, f"HEALTHCHECK command {path} is copied into the image"):
            check(os.access(os.path.join(ROOT, script), os.X_OK), f"{script} is executable")
            check("/api/v1/health" in read(script), f"{script} probes /api/v1/health")
        else:
            script = None
exposed = {p.split("/")[0] for i, r in lines if i == "EXPOSE" for p in r.split()}
entry = [json.loads(r) for i, r in lines if i == "ENTRYPOINT"]
cmd_args = [json.loads(r) for i, r in lines if i == "CMD"]
check(entry and entry[-1] == ["tensepose-server"], "ENTRYPOINT is tensepose-server")
image_cmd = {}
if check(bool(cmd_args), "CMD given"):
    image_cmd = flag_values(cmd_args[-1])
    check(image_cmd.get("host") == "0.0.0.0", "CMD --host 0.0.0.0")
    check(image_cmd.get("data") == "/data", "CMD --data /data")
    check(image_cmd.get("web") == "/app/web_client", "CMD --web /app/web_client")
    check(exposed == {image_cmd.get("port"), image_cmd.get("ws-port")},
          f"EXPOSE {sorted(exposed)} = CMD --port/--ws-port")

# The UI: what index.html loads is in the image, at the same place under --web.
web_root = image_cmd.get("web", "/app/web_client")
index = read("web_client/index.html")
importmap = json.loads(re.search(r'<script type="importmap">(.*?)</script>', index, re.S).group(1))
loaded = [u for u in importmap["imports"].values() if not u.endswith("/")]
loaded += re.findall(r'<(?:script|link)[^>]*(?:src|href)="(\./[^"]+)"', index)
ui_js = {}
for dp, _, fs in os.walk(os.path.join(ROOT, "web_client/js")):
    for f in fs:
        if f.endswith(".js"):
            rel = os.path.relpath(os.path.join(dp, f), os.path.join(ROOT, "web_client"))
            with open(os.path.join(dp, f), encoding="utf-8") as fh:
                ui_js[rel] = fh.read()
            loaded.append(rel)
for rel, text in ui_js.items():
    # new URL('../node_modules/...', import.meta.url): the Draco decoder files, fetched by name.
    for d in re.findall(r"new URL\('(\.\./node_modules/[^']+/)'", text):
        base = os.path.normpath(os.path.join(os.path.dirname(rel), d))
        names = {n for t in ui_js.values() for n in re.findall(r"\}(draco_[\w.]+)`", t)}
        check(bool(names), f"Draco decoder file names found in the UI ({sorted(names)})")
        loaded += [os.path.join(base, n) for n in names]
    for addon in re.findall(r"from '(three/addons/[^']+)'", text):
        loaded.append(importmap["imports"]["three/addons/"] + addon[len("three/addons/"):])
# Relative imports of the loaded three.js modules (three.module.js -> three.core.js, ...).
pending = [os.path.normpath(u) for u in loaded if "node_modules" in u and u.endswith(".js")]
seen = set()
while pending:
    u = pending.pop()
    if u in seen or not exists(os.path.join("web_client", u)):
        continue
    seen.add(u)
    text = read(os.path.join("web_client", u))
    for imp in re.findall(r"(?:from|import)\s*['\"](\.{1,2}/[^'\"]+\.js)['\"]", text):
        dep = os.path.normpath(os.path.join(os.path.dirname(u), imp))
        loaded.append(dep)
        pending.append(dep)
for url in sorted(set(os.path.normpath(u) for u in loaded)):
    image_path = os.path.join(web_root, url)
    check(resolve(runtime, image_path) == os.path.join("web_client", url),
          f"UI file web_client/{url} exists and is in the image at {image_path}")
check(resolve(runtime, os.path.join(web_root, "node_modules/playwright-core/package.json")) is None,
      "dev dependencies (playwright-core) are not in the image")

# ---- compose.yml ---------------------------------------------------------------------------
compose_text = read("docker/compose.yml")
try:
    import yaml  # optional: a syntax check when python3-yaml is installed
    yaml.safe_load(compose_text)
    check(True, "compose.yml parses as YAML")
except ImportError:
    print("note  python3-yaml absent: compose.yml YAML syntax not parsed")
except Exception as e:  # noqa: BLE001
    check(False, f"compose.yml parses as YAML ({e})")

for m in re.finditer(r"(?<![\w$/])(\.{1,2}(?:/[\w.-]*)*)(?=[:\s\"']|$)", compose_text, re.M):
    rel = m.group(1)
    check(os.path.exists(os.path.normpath(os.path.join(DOCKER, rel))),
          f"compose.yml path {rel} exists (relative to docker/)")
ctx = re.search(r"^\s+context:\s*(\S+)", compose_text, re.M)
dockerfile = re.search(r"^\s+dockerfile:\s*(\S+)", compose_text, re.M)
if check(ctx and dockerfile, "compose build has context and dockerfile"):
    ctx_dir = os.path.normpath(os.path.join(DOCKER, ctx.group(1)))
    check(ctx_dir == ROOT, "compose build context is the repository root")
    check(os.path.isfile(os.path.join(ctx_dir, dockerfile.group(1))),
          f"compose dockerfile {dockerfile.group(1)} exists in the context")


def compose_list(key):
    m = re.search(rf"^(\s+){key}:\s*\n((?:\1\s+- .*\n)+)", compose_text, re.M)
    if not m:
        return []
    return [v.strip().strip('"\'') for v in re.findall(r"^\s+- (.*)$", m.group(2), re.M)]


def default_value(v):
    m = re.fullmatch(r"\$\{\w+:-(.*)\}", v)
    return m.group(1) if m else v


command = [default_value(v) for v in compose_list("command")]
serve = flag_values(command) if check(bool(command), "compose server command given") else {}
for k in ("host", "port", "ws-port", "data", "web"):
    check(serve.get(k) == image_cmd.get(k), f"compose --{k} {serve.get(k)} = image CMD")
ports = re.findall(r'"\$\{TENSEPOSE_PORT:-(\d+)\}:(\d+)"', compose_text)
public = serve.get("public-stream-url", "")
if check(len(ports) == 1, "nginx publishes one port (TENSEPOSE_PORT)"):
    host_port, proxy_port = ports[0]
    m = re.fullmatch(r"wss?://[^/:]+:(\d+)", public)
    check(m is not None and m.group(1) == host_port,
          f"--public-stream-url {public!r} is ws(s)://HOST:{host_port} (the proxy, no path)")
check(re.search(r"tensepose-data:/data\b", compose_text) is not None, "compose mounts the data volume at /data")
check(re.search(r"^volumes:\s*\n\s+tensepose-data:", compose_text, re.M) is not None,
      "compose declares the tensepose-data volume")
check(re.search(r"\./nginx\.conf:/etc/nginx/conf\.d/default\.conf", compose_text) is not None,
      "compose mounts docker/nginx.conf as nginx's default server")
services = re.findall(r"^  (\w[\w-]*):\s*$", compose_text.split("\nvolumes:")[0], re.M)
check("tensepose" in services and "nginx" in services, f"compose services {services}")

# ---- nginx.conf ----------------------------------------------------------------------------
nginx = read("docker/nginx.conf")
upstreams = dict(re.findall(r"upstream\s+(\w+)\s*\{\s*server\s+([\w.:-]+);", nginx))
check(upstreams.get("tensepose_http") == f"tensepose:{serve.get('port')}",
      f"nginx HTTP upstream {upstreams.get('tensepose_http')} = service tensepose, --port")
check(upstreams.get("tensepose_ws") == f"tensepose:{serve.get('ws-port')}",
      f"nginx WS upstream {upstreams.get('tensepose_ws')} = service tensepose, --ws-port")
listen = re.findall(r"^\s*listen\s+(\d+)\s*;", nginx, re.M)
check(ports and listen == [ports[0][1]], f"nginx listens on {listen} = the published container port")
loc = re.search(r"location\s+~\s+(\S+)\s*\{([^}]*)\}", nginx)
if check(loc is not None, "nginx has a regex location for the stream"):
    check(re.search(loc.group(1), "/api/v1/sessions/3f0c9a8e5b7d41c2a6e0f1b2c3d4e5f6/stream") is not None
          and re.search(loc.group(1), "/api/v1/sessions/3f0c/pose") is None,
          "the stream location matches /api/v1/sessions/{id}/stream only")
    check("proxy_pass http://tensepose_ws;" in loc.group(2), "stream location proxies to the ws upstream, URI unchanged")
    check(re.search(r"proxy_set_header\s+Upgrade\s+\$http_upgrade", loc.group(2)) is not None and
          re.search(r"proxy_set_header\s+Connection\s+\$connection_upgrade", loc.group(2)) is not None,
          "stream location passes the Upgrade headers")
check(re.search(r"location\s+/\s*\{[^}]*proxy_pass http://tensepose_http;", nginx) is not None,
      "location / proxies to the HTTP upstream")

# ---- the edge limits: included where compose mounts them, zones defined where used ---------
includes = re.findall(r"^([ \t]*)include\s+tensepose/([\w.-]+)\s*;", nginx, re.M)
check(("", "nginx-limits.conf") in includes, "nginx.conf includes tensepose/nginx-limits.conf at http level")
check(any(name == "nginx-limits-server.conf" and indent for indent, name in includes),
      "nginx.conf includes tensepose/nginx-limits-server.conf inside its server")
for _, name in includes:
    if check(exists(f"docker/{name}"), f"docker/{name} (included by nginx.conf) exists"):
        check(re.search(rf"\./{re.escape(name)}:/etc/nginx/tensepose/{re.escape(name)}\b", compose_text)
              is not None, f"compose mounts docker/{name} at /etc/nginx/tensepose/{name}")
if exists("docker/nginx-limits.conf") and exists("docker/nginx-limits-server.conf"):
    defined = set(re.findall(r"zone=(\w+):", read("docker/nginx-limits.conf")))
    server_part = read("docker/nginx-limits-server.conf")
    used = set(re.findall(r"limit_req\s+zone=(\w+)", server_part)) | \
        set(re.findall(r"limit_conn\s+(\w+)\s+\d+", server_part))
    check(used and used <= defined, f"limit zones used {sorted(used)} are defined {sorted(defined)}")
    check(re.search(r"client_max_body_size\s+64m;", server_part) is not None,
          "nginx's client_max_body_size is the server's default --max-body-bytes (64 MiB)")

# ---- the cluster: compose profile "cluster" and nginx-cluster.conf (check_cluster.py) -------
check_cluster.run(check, read, flag_values, default_value, compose_text, image_cmd, includes)

print(f"check_static: {checks - len(failures)}/{checks} checks passed")
sys.exit(1 if failures else 0)
