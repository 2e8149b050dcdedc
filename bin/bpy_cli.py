"""Blender's command line for the ``bpy`` module (the PyPI wheel), run by that venv's Python.

    <venv>/bin/python bin/bpy_cli.py [-b] [--factory-startup] [FILE.blend] [-E ENGINE] [-o PATH]
        [-F FORMAT] [-f FRAME | -a] [--addons A,B] [--python FILE] [--python-expr EXPR]
        [--python-exit-code N] [-t N] [-- ARGS for the scripts]

The wheel is Blender without its executable: ``import bpy`` gives the factory scene and nothing
reads Blender's command line. This script reads the subset of it that VCT's tests, benchmarks and
scripts use, in order, as Blender does (an option acts on the file loaded before it), so that
``bin/bpy-blender`` can stand in for ``blender`` wherever they run it. Unknown options are reported
and skipped. Scripts see ``sys.argv`` as in Blender: the whole command line, ``--`` included.

Exit code: that of ``sys.exit`` in a script; N (``--python-exit-code``) after an exception in a
script; 1 when a frame could not be rendered (Blender's ``-b -f`` after an engine error); else 0.
"""
import os
import runpy
import sys
import traceback

ARGS = sys.argv[1:]
OWN = ARGS[:ARGS.index('--')] if '--' in ARGS else list(ARGS)
sys.argv = ['blender'] + ARGS  # what scripts see in Blender

import bpy  # noqa: E402
import addon_utils  # noqa: E402

# Options with a value, as in Blender's creator_args.
WITH_VALUE = {'-E', '--engine', '-o', '--render-output', '-F', '--render-format', '-f',
              '--render-frame', '--addons', '-P', '--python', '--python-expr',
              '--python-exit-code', '-t', '--threads', '--log-level', '--log', '-s',
              '--frame-start', '-e', '--frame-end', '--python-text'}
IGNORED = {'-b', '--background', '--factory-startup', '-noaudio', '--quiet', '-q',
           '--disable-crash-handler', '--disable-abort-handler', '-y', '--enable-autoexec',
           '--debug-exit-on-error'}

python_exit_code = 0
if '--python-exit-code' in OWN:
    python_exit_code = int(OWN[OWN.index('--python-exit-code') + 1])
status = 0


def _script_failed():
    traceback.print_exc()
    sys.stderr.flush()
    if python_exit_code:
        sys.stdout.flush()
        os._exit(python_exit_code)


def _run_python(path):
    try:
        runpy.run_path(path, run_name='__main__')
    except SystemExit:
        raise
    except BaseException:  # noqa: B902 - Blender prints any exception of a script and goes on
        _script_failed()


def _run_expr(expr):
    try:
        exec(compile(expr, '<string>', 'exec'), {'__name__': '__main__', 'bpy': bpy})
    except SystemExit:
        raise
    except BaseException:  # noqa: B902
        _script_failed()


def _render(**kw):
    """bpy.ops.render.render; an error report becomes Blender's 'Error: ...' line and status 1."""
    global status
    try:
        bpy.ops.render.render(write_still=not kw.get('animation'), **kw)
    except RuntimeError:
        # The operator has printed its error report ('Error: ...') already.
        status = 1


def main():
    if '--factory-startup' in OWN:
        bpy.ops.wm.read_factory_settings(use_empty=False)
    else:
        # Blender reads the user's preferences (and enables their add-ons) and startup file.
        bpy.ops.wm.read_userpref()
        bpy.ops.wm.read_homefile()
    i = 0
    while i < len(OWN):
        arg = OWN[i]
        val = OWN[i + 1] if arg in WITH_VALUE and i + 1 < len(OWN) else None
        i += 2 if arg in WITH_VALUE else 1
        scene = bpy.context.scene
        if arg in IGNORED or arg == '--python-exit-code':
            continue
        if arg in {'-E', '--engine'}:
            scene.render.engine = val
        elif arg in {'-o', '--render-output'}:
            scene.render.filepath = val
        elif arg in {'-F', '--render-format'}:
            scene.render.image_settings.file_format = val
        elif arg in {'-s', '--frame-start'}:
            scene.frame_start = int(val)
        elif arg in {'-e', '--frame-end'}:
            scene.frame_end = int(val)
        elif arg in {'-t', '--threads'}:
            n = int(val)
            scene.render.threads_mode = 'AUTO' if n == 0 else 'FIXED'
            if n:
                scene.render.threads = n
        elif arg in {'-f', '--render-frame'}:
            scene.frame_set(int(val))
            # Blender's -f fills the #'s of the output path with the frame; write_still does not.
            path = scene.render.filepath
            scene.render.filepath = scene.render.frame_path(frame=int(val))
            _render()
            scene.render.filepath = path
        elif arg in {'-a', '--render-anim'}:
            _render(animation=True)
        elif arg == '--addons':
            for name in val.split(','):
                if name and addon_utils.check(name)[1] is False:
                    addon_utils.enable(name, default_set=True, persistent=True)
        elif arg in {'-P', '--python'}:
            _run_python(val)
        elif arg == '--python-expr':
            _run_expr(val)
        elif arg in {'--log-level', '--log'}:
            continue
        elif not arg.startswith('-'):
            try:
                bpy.ops.wm.open_mainfile(filepath=os.path.abspath(arg), load_ui=False)
            except RuntimeError as ex:
                print("Error: cannot read file '%s': %s" % (arg, ex), flush=True)
                sys.stdout.flush()
                os._exit(1)
        else:
            print("bpy_cli: option '%s' not supported by the bpy stand-in, ignored" % arg,
                  file=sys.stderr)


try:
    main()
except SystemExit as ex:
    status = ex.code if isinstance(ex.code, int) else (0 if ex.code is None else 1)
    if not isinstance(ex.code, (int, type(None))):
        print(ex.code, file=sys.stderr)
sys.stdout.flush()
sys.stderr.flush()
print("Blender quit", flush=True)
# Like Blender's exit: no interpreter teardown (the bpy module and the renderer's threads stay).
os._exit(status)
