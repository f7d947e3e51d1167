"""vtk_check.py MESH.vtu PATCHES.vtp CELLS FACES: VTK's own XML readers (python3-vtk9) open our
files: the cell and face counts are ours, every cell has a positive volume by VTK's measure (its
wedge node order differs from Gmsh's), and the patch names are there."""
import sys

import vtk

vtu, vtp, cells, faces = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName(vtu)
r.Update()
g = r.GetOutput()
if r.GetErrorCode() != 0 or g.GetNumberOfCells() != cells:
    sys.exit(f"FAIL: {vtu}: {g.GetNumberOfCells()} cells read, {cells} written (error code {r.GetErrorCode()})")
size = vtk.vtkCellSizeFilter()
size.SetInputData(g)
size.ComputeVolumeOn()
size.Update()
lo, hi = size.GetOutput().GetCellData().GetArray("Volume").GetRange()
if not lo > 0.0:
    sys.exit(f"FAIL: {vtu}: a cell volume by VTK is {lo}")
if g.GetCellData().GetArray("layer") is None:
    sys.exit(f"FAIL: {vtu}: no cell data 'layer'")
p = vtk.vtkXMLPolyDataReader()
p.SetFileName(vtp)
p.Update()
d = p.GetOutput()
if p.GetErrorCode() != 0 or d.GetNumberOfCells() != faces:
    sys.exit(f"FAIL: {vtp}: {d.GetNumberOfCells()} faces read, {faces} written")
names = d.GetFieldData().GetAbstractArray("patch_names")
got = [names.GetValue(i) for i in range(names.GetNumberOfValues())]
want = ["hub", "shroud", "blade", "inlet", "outlet", "periodic_lower", "periodic_upper"]
if got != want:
    sys.exit(f"FAIL: {vtp}: patch names {got}")
print(f"ok: {vtu}: {cells} cells, volumes {lo:.3e} .. {hi:.3e}; {vtp}: {faces} faces")
