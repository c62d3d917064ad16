"""Regenerate (or, with --check, verify) the committed generated trailer modules.

    python -m trailer_gym.trailer.derivation          # rewrite trailer_gym/trailer/_generated/*.py
    python -m trailer_gym.trailer.derivation --check  # exit 1 if the committed files differ
"""

import argparse
import sys

MISSING_SYMPY = ("python -m trailer_gym.trailer.derivation needs sympy, which is not installed: install the [derive] extra "
                 "(pip install -e '.[derive]', which pins the sympy version the committed files were printed with)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m trailer_gym.trailer.derivation", description=__doc__.splitlines()[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args(argv)
    try:
        from trailer_gym.trailer.derivation.codegen import GENERATED_DIR, module_name, render
    except ModuleNotFoundError as exc:
        if exc.name != "sympy" and not (exc.name or "").startswith("sympy."):
            raise
        print(f"error: {MISSING_SYMPY}", file=sys.stderr)
        return 2
    stale = []
    for rigid in (False, True):
        path = GENERATED_DIR / f"{module_name(rigid)}.py"
        text = render(rigid)
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(path)
        else:
            path.write_text(text)
            print(f"wrote {path}")
    for path in stale:
        print(f"stale: {path} (run python -m trailer_gym.trailer.derivation)", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    raise SystemExit(main())
