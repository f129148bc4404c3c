#!/usr/bin/env python3
"""Checks that VTK's XDMF reader (ParaView's "XDMF Reader") opens a snapshot's
.xmf sidecar and sees the same values as the HDF5 file.

usage: check_xdmf.py SNAPSHOT.xmf SNAPSHOT.h5   (needs `pip install vtk h5py`)
"""
import sys

import h5py
import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXdmf2 import vtkXdmfReader


def fail(msg):
    print(f"check_xdmf: {msg}", file=sys.stderr)
    sys.exit(1)


def main():
    if len(sys.argv) != 3:
        fail("usage: check_xdmf.py SNAPSHOT.xmf SNAPSHOT.h5")
    xmf, h5 = sys.argv[1:]
    reader = vtkXdmfReader()
    reader.SetFileName(xmf)
    reader.Update()
    grid = reader.GetOutputDataObject(0)
    with h5py.File(h5, "r") as f:
        p = f["PartType0"]
        n = p["Coordinates"].shape[0]
        if grid.GetNumberOfPoints() != n:
            fail(f"{grid.GetNumberOfPoints()} points, expected {n}")
        if not np.array_equal(vtk_to_numpy(grid.GetPoints().GetData()), p["Coordinates"][:]):
            fail("point coordinates differ from Coordinates")
        data = grid.GetPointData()
        for name in p:
            if name == "Coordinates":
                continue
            array = data.GetArray(name)
            if array is None:
                fail(f"no point array {name}")
            if not np.array_equal(vtk_to_numpy(array), p[name][:]):
                fail(f"point array {name} differs from the dataset")
    print(f"check_xdmf: {xmf}: {n} points, all arrays match")


if __name__ == "__main__":
    main()
