# Sourced by the scripts that build the Wasm (build-web.sh, package.sh): puts
# npm's binaryen (wasm-opt) and cargo's tools first on PATH, and refuses any
# other wasm-opt (Debian's is too old and breaks the output).
export PATH="$PWD/web/node_modules/.bin:$HOME/.cargo/bin:$PATH"
case "$(command -v wasm-opt || true)" in
  "$PWD"/web/node_modules/.bin/*) ;;
  *) echo "wasm-opt must come from web/node_modules (npm binaryen); run scripts/setup.sh" >&2; exit 1 ;;
esac
