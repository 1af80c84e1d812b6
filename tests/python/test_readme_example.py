"""The README's Python example runs as written and prints a pose close to the truth."""
import os
import re
import subprocess

from conftest import REPO


def readme_example():
    text = open(os.path.join(REPO, "README.md")).read()
    m = re.search(r"<!-- python example: tests/python/test_readme_example.py -->\s*```bash\n(.*?)```",
                  text, re.S)
    assert m, "the README's Python example is missing its marker"
    return m.group(1)


def test_the_readme_example_runs_and_is_right():
    command = readme_example()
    assert command.startswith("PYTHONPATH=build/python python3 -c")
    # The same command against this build's module and this build's Python.
    env = dict(os.environ, PYTHONPATH=os.environ.get("UAFUSION_PYTHON_PATH", "build/python"))
    python = os.environ.get("UAFUSION_PYTHON", "python3")
    script = command.split("-c", 1)[1].strip()
    assert script[0] == "'" and script.rstrip()[-1] == "'"
    out = subprocess.run([python, "-c", script.strip()[1:-1]], cwd=REPO, env=env, check=True,
                         capture_output=True, text=True).stdout
    assert out.startswith("success"), out
    err_R, err_t = map(float, re.search(r"errors \(deg\): R ([\d.e-]+) t ([\d.e-]+)", out).groups())
    assert err_R < 0.3 and err_t < 2.0, out
