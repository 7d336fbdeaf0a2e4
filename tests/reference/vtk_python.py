"""The VTK readers for the read-back tests, from whichever Python has them: Debian's
python3-vtk9 (vtkmodules in /usr/bin/python3) or ParaView's (pvpython; python3-paraview
conflicts with python3-vtk9, so a machine has one or the other). Imported from
/usr/bin/python3 without vtkmodules, it runs the calling script again under pvpython."""
import os
import shutil
import sys
import types

try:
    from vtkmodules import vtkIOXML
    from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: F401
except ImportError:
    pvpython = shutil.which("pvpython")
    if pvpython and not os.environ.get("TRIBODEM_VTK_REEXEC"):
        os.environ["TRIBODEM_VTK_REEXEC"] = "1"
        main = sys.modules["__main__"].__file__
        os.execv(pvpython, [pvpython, os.path.abspath(main)] + sys.argv[1:])
    sys.exit("no VTK for Python: install python3-vtk9 (scripts/install-deps does, when ParaView's Python is absent) "
             "or ParaView's python3-paraview")

vtk = types.SimpleNamespace(**{n: getattr(vtkIOXML, n) for n in dir(vtkIOXML) if n.startswith("vtk")})
