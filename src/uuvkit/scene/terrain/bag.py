"""Bathymetric Attributed Grid (BAG, Open Navigation Surface 1.x): read and write.

A BAG is an HDF5 file with a group ``BAG_root`` holding ``elevation`` and ``uncertainty``
(float32 ``(rows, columns)``, m, elevation positive up, 1e6 where there is no data; row 0 is
the **southern** edge, as GDAL's BAG driver reads it) and ``metadata``: ISO 19139 XML (one byte
per element) whose ``gmd:MD_Georectified`` gives the grid (``dimensionSize`` and
``resolution`` of the row and column axes, ``cornerPoints``: the south-west and north-east
nodes) and whose ``gmd:referenceSystemInfo`` gives the horizontal CRS (WKT, or an EPSG code).
The layout is the one GDAL's ``frmts/hdf5/bagdataset.cpp`` reads and writes; the tests read
the files written here with GDAL (rasterio) too. h5py is imported on first use.
"""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError
from uuvkit.scene.files import check_grid_size
from uuvkit.scene.terrain.field import MAX_GRID_NODES

#: The no-data value of BAG layers.
BAG_NODATA = 1.0e6
_NS = {"gmd": "http://www.isotc211.org/2005/gmd", "gco": "http://www.isotc211.org/2005/gco",
       "gml": "http://www.opengis.net/gml", "gmi": "http://www.isotc211.org/2005/gmi"}


@dataclass(frozen=True, kw_only=True)
class BagGrid:
    """The layers and georeferencing of a BAG.

    Attributes
    ----------
    x, y
        ``(columns,)``, ``(rows,)`` increasing node coordinates in the CRS (m or degrees).
    elevation, uncertainty
        ``(rows, columns)`` m, NaN where the file has no data; row 0 at the smallest y.
    crs
        The horizontal CRS as the file gives it (WKT or ``EPSG:n``).
    """

    x: FloatArray
    y: FloatArray
    elevation: FloatArray
    uncertainty: FloatArray
    crs: str


def _georeference(xml: str, shape: tuple[int, int]) -> tuple[FloatArray, FloatArray, str]:
    """Node coordinates and CRS from the ISO XML metadata."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise SceneError(f"BAG metadata is not XML: {exc}", field="terrain.file") from None
    rect = ".//gmd:spatialRepresentationInfo/gmd:MD_Georectified"
    sizes: dict[str, int] = {}
    for dim in root.findall(f"{rect}/gmd:axisDimensionProperties/gmd:MD_Dimension", _NS):
        name = dim.find("gmd:dimensionName/gmd:MD_DimensionNameTypeCode", _NS)
        size = dim.find("gmd:dimensionSize/gco:Integer", _NS)
        if name is not None and size is not None and size.text:
            sizes[(name.get("codeListValue") or name.text or "").strip()] = int(size.text)
    if sizes and (sizes.get("row"), sizes.get("column")) != shape:
        raise SceneError(f"BAG metadata says {sizes.get('row')} x {sizes.get('column')} nodes, "
                         f"the elevation layer is {shape[0]} x {shape[1]}", field="terrain.file")
    corner_node = root.find(f"{rect}/gmd:cornerPoints", _NS)
    # gml:coordinates in the GML 3.1 or 3.2 namespace (GDAL writes 3.2)
    found = [n.text for n in (corner_node.iter() if corner_node is not None else ())
             if n.tag.rsplit("}", 1)[-1] == "coordinates" and n.text]
    if not found:
        raise SceneError("BAG metadata has no cornerPoints", field="terrain.file")
    corners = found[0].strip()
    try:
        (x0, y0), (x1, y1) = ([float(v) for v in c.split(",")[:2]] for c in corners.split())
    except ValueError:
        raise SceneError(f"BAG cornerPoints {corners!r} are not two x,y pairs",
                         field="terrain.file") from None
    code = ".//gmd:referenceSystemInfo/gmd:MD_ReferenceSystem/gmd:referenceSystemIdentifier/" \
        "gmd:RS_Identifier"
    crs = ""
    for ident in root.findall(code, _NS):
        value = ident.find("gmd:code/gco:CharacterString", _NS)
        space = ident.find("gmd:codeSpace/gco:CharacterString", _NS)
        text = (value.text or "").strip() if value is not None else ""
        if not text or text.upper().startswith("VERT_CS") or "VERTCRS" in text.upper()[:10]:
            continue  # the vertical datum: not needed (elevations are positive up)
        space_text = (space.text or "").strip().upper() if space is not None else ""
        crs = f"EPSG:{text}" if space_text == "EPSG" and text.isdigit() else text
        break
    if not crs:
        raise SceneError("BAG metadata has no horizontal reference system",
                         field="terrain.file")
    rows, cols = shape
    return np.linspace(x0, x1, cols), np.linspace(y0, y1, rows), crs


def read_bag(path: Path) -> BagGrid:
    """Read a BAG's elevation and uncertainty layers and georeferencing (one-line errors)."""
    import h5py

    from uuvkit.scene.hdf5_check import check_hdf5_heaps

    check_hdf5_heaps(path, "terrain.file")  # before any HDF5 code: a corrupt heap hangs it
    try:
        with h5py.File(path, "r") as handle:
            root = handle.get("BAG_root")
            if root is None or "elevation" not in root:
                raise SceneError(f"{path.name!r} has no BAG_root/elevation: not a BAG",
                                 field="terrain.file")
            for name in ("elevation", "uncertainty"):
                if name in root:  # an HDF5 shape is metadata: checked before any value is read
                    check_grid_size(tuple(root[name].shape), path.name, MAX_GRID_NODES)
            elevation = np.asarray(root["elevation"][...], dtype=np.float64)
            if "uncertainty" in root:
                uncertainty = np.asarray(root["uncertainty"][...], dtype=np.float64)
            else:
                uncertainty = np.full(elevation.shape, np.nan)
            raw = root["metadata"][...] if "metadata" in root else None
    except OSError as exc:
        raise SceneError(f"cannot read {path.name!r} as a BAG (HDF5): {exc}",
                         field="terrain.file") from None
    if elevation.ndim != 2 or uncertainty.shape != elevation.shape:
        raise SceneError(f"BAG layers have shapes {elevation.shape} and {uncertainty.shape}",
                         field="terrain.file")
    if raw is None:
        raise SceneError("BAG has no BAG_root/metadata", field="terrain.file")
    xml = b"".join(np.asarray(raw).ravel().tolist()).decode("utf-8", "replace") \
        if np.asarray(raw).dtype.kind == "S" else str(raw)
    x, y, crs = _georeference(xml, elevation.shape)
    for layer in (elevation, uncertainty):
        layer[~np.isfinite(layer) | (np.abs(layer) >= 0.99 * BAG_NODATA)] = np.nan
    return BagGrid(x=x, y=y, elevation=elevation, uncertainty=uncertainty, crs=crs)


def _metadata_xml(x: FloatArray, y: FloatArray, crs_wkt: str) -> str:
    """The minimal ISO 19139 metadata a BAG reader needs (grid and CRS)."""
    def dim(name: str, size: int, res: float) -> str:
        return (f'<gmd:axisDimensionProperties><gmd:MD_Dimension><gmd:dimensionName>'
                f'<gmd:MD_DimensionNameTypeCode codeList="http://www.isotc211.org/2005/resources/'
                f'Codelist/gmxCodelists.xml#MD_DimensionNameTypeCode" codeListValue="{name}">'
                f'{name}</gmd:MD_DimensionNameTypeCode></gmd:dimensionName><gmd:dimensionSize>'
                f'<gco:Integer>{size}</gco:Integer></gmd:dimensionSize><gmd:resolution>'
                f'<gco:Measure uom="m">{res!r}</gco:Measure></gmd:resolution></gmd:MD_Dimension>'
                f'</gmd:axisDimensionProperties>')
    wkt = crs_wkt.replace("&", "&amp;").replace("<", "&lt;")
    return ('<?xml version="1.0"?>\n<gmi:MI_Metadata '
            + " ".join(f'xmlns:{k}="{v}"' for k, v in _NS.items()) + '>'
            '<gmd:spatialRepresentationInfo><gmd:MD_Georectified><gmd:numberOfDimensions>'
            '<gco:Integer>2</gco:Integer></gmd:numberOfDimensions>'
            + dim("row", y.size, float(y[1] - y[0])) + dim("column", x.size, float(x[1] - x[0]))
            + '<gmd:cellGeometry><gmd:MD_CellGeometryCode codeList="http://www.isotc211.org/2005/'
            'resources/Codelist/gmxCodelists.xml#MD_CellGeometryCode" codeListValue="point">'
            'point</gmd:MD_CellGeometryCode></gmd:cellGeometry>'
            '<gmd:transformationParameterAvailability><gco:Boolean>1</gco:Boolean>'
            '</gmd:transformationParameterAvailability><gmd:checkPointAvailability>'
            '<gco:Boolean>0</gco:Boolean></gmd:checkPointAvailability><gmd:cornerPoints>'
            '<gml:Point gml:id="id1"><gml:coordinates decimal="." cs="," ts=" ">'
            f'{float(x[0])!r},{float(y[0])!r} {float(x[-1])!r},{float(y[-1])!r}'
            '</gml:coordinates></gml:Point>'
            '</gmd:cornerPoints><gmd:pointInPixel><gmd:MD_PixelOrientationCode>center'
            '</gmd:MD_PixelOrientationCode></gmd:pointInPixel></gmd:MD_Georectified>'
            '</gmd:spatialRepresentationInfo><gmd:referenceSystemInfo><gmd:MD_ReferenceSystem>'
            '<gmd:referenceSystemIdentifier><gmd:RS_Identifier><gmd:code><gco:CharacterString>'
            f'{wkt}</gco:CharacterString></gmd:code><gmd:codeSpace><gco:CharacterString>WKT'
            '</gco:CharacterString></gmd:codeSpace></gmd:RS_Identifier>'
            '</gmd:referenceSystemIdentifier></gmd:MD_ReferenceSystem></gmd:referenceSystemInfo>'
            '</gmi:MI_Metadata>\n')


def bag_bytes(x: FloatArray, y: FloatArray, elevation: FloatArray, uncertainty: FloatArray,
              crs_wkt: str) -> bytes:
    """A BAG file's bytes: node coordinates ``x (columns,)``, ``y (rows,)`` increasing, layers
    ``(rows, columns)`` m (row 0 at y[0], the south; NaN written as the no-data value)."""
    import h5py

    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as handle:
        root = handle.create_group("BAG_root")
        root.attrs["Bag Version"] = np.bytes_(b"1.6.2")
        for name, layer in (("elevation", elevation), ("uncertainty", uncertainty)):
            data = np.where(np.isfinite(layer), layer, BAG_NODATA).astype(np.float32)
            root.create_dataset(name, data=data, track_times=False)  # reproducible bytes
        text = _metadata_xml(np.asarray(x, float), np.asarray(y, float), crs_wkt).encode()
        root.create_dataset("metadata", data=np.frombuffer(text, dtype="S1"), track_times=False)
        root.create_dataset("tracking_list", shape=(0,), track_times=False, dtype=np.dtype(
            [("row", "<u4"), ("col", "<u4"), ("depth", "<f4"), ("uncertainty", "<f4"),
             ("track_code", "u1"), ("list_series", "<u2")]))
    return buffer.getvalue()
