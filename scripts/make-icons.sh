#!/usr/bin/env bash
# Renders web/public/icons/icon.svg to the PNG icons of the web app manifest with
# headless Chromium. Run it after changing the SVG; the PNGs are committed.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
icons="$ROOT/web/public/icons"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
render() { # size, output, padding-percent
  cat > "$tmp/page.html" <<HTML
<html><body style="margin:0;background:#16202c"><img src="file://$icons/icon.svg" style="display:block;width:$(( $1 - 2 * $1 * $3 / 100 ))px;height:$(( $1 - 2 * $1 * $3 / 100 ))px;margin:$(( $1 * $3 / 100 ))px"></body></html>
HTML
  "$CHROMIUM" --headless --no-sandbox --disable-gpu --hide-scrollbars --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$tmp/profile" \
    --window-size="$1,$1" --screenshot="$2" "file://$tmp/page.html" 2>/dev/null
  note "wrote $2"
}
render 192 "$icons/icon-192.png" 0
render 512 "$icons/icon-512.png" 0
render 512 "$icons/icon-maskable-512.png" 12
