#!/usr/bin/env bash
# Build everything yade_ext needs, idempotently:
#   1. Debian packages (tools/apt-packages.txt), only those missing;
#   2. YADE 2025.2.0 from Debian trixie's source package, built once per machine and cached
#      outside the clone (keyed by YADE version + build options), reused by every clone;
#   3. the yade_ext C++ plugin (cpp/*.cpp), built into this clone's build/ with YADE's own
#      flags, and a per-clone YADE prefix (build/prefix) that links the cached YADE + our plugin.
# Re-running when nothing changed takes a few seconds.
#
# Environment:
#   YADE_EXT_CACHE   cache root (default /var/cache/yade_ext)
#   YADE_EXT_JOBS    parallel compile jobs (default: number of cores)
#   YADE_EXT_UNITY   the plugin's unity batches (default: YADE_EXT_JOBS; 0 compiles each cpp/*.cpp on
#                    its own, quicker when one small source is edited again and again)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=tools/yade-config.sh
source "$ROOT/tools/yade-config.sh"

log() { printf '[build] %s\n' "$*" >&2; }

# Keep pyenv's interpreter out of everything below: YADE and our package run on Debian's python3.
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
unset PYENV_VERSION PYTHONPATH PYTHONHOME || true

# ---------------------------------------------------------------- 1. Debian packages
install_apt_packages() {
    local wanted missing=()
    wanted=$(grep -v '^\s*#' "$ROOT/tools/apt-packages.txt" | grep -v '^\s*$')
    for p in $wanted; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    if ((${#missing[@]})); then
        log "installing Debian packages: ${missing[*]}"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >&2
    fi
}

# ---------------------------------------------------------------- 2. YADE (cached)
fetch_yade_source() {
    local dl="$YADE_CACHE_ROOT/downloads"
    mkdir -p "$dl"
    local tarball="$dl/yade_${YADE_VERSION}.orig.tar.bz2"
    if [[ -f "$tarball" ]] && echo "$YADE_SHA256  $tarball" | sha256sum -c --status; then
        echo "$tarball"; return
    fi
    rm -f "$tarball"
    # A private apt configuration (own sources and lists dirs) so that the machine's own
    # sources and package lists stay untouched.
    local aptdir="$YADE_CACHE_ROOT/apt-trixie-src"
    mkdir -p "$aptdir/sources" "$aptdir/lists/partial"
    cat > "$aptdir/sources/trixie-src.sources" <<EOF
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: trixie
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
    local opts=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$aptdir/sources"
                -o "Dir::State::Lists=$aptdir/lists")
    log "downloading YADE ${YADE_VERSION} source (Debian trixie source package)"
    apt-get "${opts[@]}" update -qq >&2
    # Only the .orig tarball is served; the .dsc/.asc/debian.tar.xz requests fail, which is expected.
    # Any Debian revision of this upstream version ships the same .orig tarball.
    (cd "$dl" && apt-get "${opts[@]}" source --download-only yade >/dev/null 2>&1 || true)
    [[ -f "$tarball" ]] || { log "ERROR: could not download $tarball (trixie's yade source package: $(ls "$dl" | tr '\n' ' '))"; exit 1; }
    if ! echo "$YADE_SHA256  $tarball" | sha256sum -c --status; then
        log "ERROR: SHA-256 mismatch for $tarball (expected $YADE_SHA256)"; rm -f "$tarball"; exit 1
    fi
    echo "$tarball"
}

build_yade() {
    if [[ -f "$YADE_STAMP" ]]; then return; fi
    mkdir -p "$YADE_CACHE_ROOT"
    exec 9>"$YADE_CACHE_ROOT/.lock-$YADE_KEY"
    log "waiting for the YADE build lock" ; flock 9
    if [[ -f "$YADE_STAMP" ]]; then return; fi   # another process finished it meanwhile
    local tarball; tarball=$(fetch_yade_source)
    rm -rf "$YADE_SRC" "$YADE_BUILD" "$YADE_INSTALL"
    mkdir -p "$YADE_DIR"
    log "extracting into $YADE_SRC"
    tar -xjf "$tarball" -C "$YADE_DIR"
    mv "$YADE_DIR/trunk-${YADE_VERSION}" "$YADE_SRC"
    local patch
    for patch in "$YADE_PATCH_DIR"/*.patch; do
        [[ -f "$patch" ]] || continue
        log "patching YADE: $(basename "$patch")"
        patch -d "$YADE_SRC" -p1 --forward --quiet < "$patch" || { log "ERROR: $patch does not apply"; exit 1; }
    done
    # (ccache helps only a rebuild in the same folder: the unity sources include YADE's files by
    # absolute path, so another cache key, i.e. other options or patches, compiles everything again)
    export CCACHE_DIR="$YADE_CACHE_ROOT/ccache" CCACHE_MAXSIZE=5G
    log "configuring YADE: ${YADE_CMAKE_OPTIONS[*]}"
    cmake -S "$YADE_SRC" -B "$YADE_BUILD" -G Ninja \
        -DCMAKE_INSTALL_PREFIX="$YADE_INSTALL" \
        -DPYTHON_EXECUTABLE=/usr/bin/python3 \
        -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
        -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
        "${YADE_CMAKE_OPTIONS[@]}" > "$YADE_DIR/configure.log" 2>&1 \
        || { log "ERROR: cmake failed, see $YADE_DIR/configure.log"; exit 1; }
    local t0=$SECONDS
    log "building YADE with $JOBS jobs (log: $YADE_DIR/build.log); this is the long step"
    ninja -C "$YADE_BUILD" -j "$JOBS" > "$YADE_DIR/build.log" 2>&1 \
        || { log "ERROR: YADE build failed, see $YADE_DIR/build.log"; tail -30 "$YADE_DIR/build.log" >&2; exit 1; }
    ninja -C "$YADE_BUILD" install > "$YADE_DIR/install.log" 2>&1 \
        || { log "ERROR: YADE install failed, see $YADE_DIR/install.log"; exit 1; }
    echo "yade ${YADE_VERSION} built in $((SECONDS - t0)) s with ${YADE_CMAKE_OPTIONS[*]}" > "$YADE_STAMP"
    log "YADE built in $((SECONDS - t0)) s"
}

# ---------------------------------------------------------------- 3. plugin + per-clone prefix
build_plugin() {
    /usr/bin/python3 "$ROOT/tools/build_plugin.py" \
        --yade-build "$YADE_BUILD" --yade-lib "$YADE_LIBDIR" --yade-bin "$YADE_INSTALL/bin" \
        --out "$ROOT/build" --jobs "$JOBS"
}

JOBS="${YADE_EXT_JOBS:-$(nproc)}"
install_apt_packages
build_yade
build_plugin
