"""A printable calibration target: the configured pattern at true scale, as PDF and PNG.

The printed face is the one the labellers and the demo expect (:func:`demo.camera.board_texture`:
square (0, 0) black, ChArUco markers as OpenCV >= 4.6 prints them, the white border out to
``border_size``). The PDF page is the smallest ISO A paper it fits on (with margins and a line of
text: type, corners, square and marker size, board size); the PNG carries its resolution (pHYs),
so printing it at 100 % is true scale too. Pure Python (numpy, OpenCV, zlib); never imports rospy.
"""
import os
import struct
import zlib

import cv2
import numpy as np

from ..fileio import atomic_write_bytes

MM_PER_INCH = 25.4
PT_PER_MM = 72.0 / MM_PER_INCH
MARGIN_MM = 10.0          # around the board on the sheet
TEXT_MM = 14.0            # below the board, for the caption
PAPERS = (("A4", 210.0, 297.0), ("A3", 297.0, 420.0), ("A2", 420.0, 594.0), ("A1", 594.0, 841.0),
          ("A0", 841.0, 1189.0))


def board_size_mm(pattern):
    """Printed board ``(width, height)`` in mm: the squares and the white border to the edge."""
    x0, x1, y0, y1 = pattern.extent
    w = max(x1 - x0, (pattern.nx + 1) * pattern.size)
    h = max(y1 - y0, (pattern.ny + 1) * pattern.size)
    return w * 1000.0, h * 1000.0


def paper_for(width_mm, height_mm):
    """``(name, sheet width mm, sheet height mm)``: the smallest A paper the board fits on with its
    margins and caption, portrait first; ``("larger than A0: print in pieces", w, h)`` otherwise."""
    need_w, need_h = width_mm + 2 * MARGIN_MM, height_mm + 2 * MARGIN_MM + TEXT_MM
    for name, w, h in PAPERS:
        if need_w <= w and need_h <= h:
            return f"{name} portrait", w, h
        if need_w <= h and need_h <= w:
            return f"{name} landscape", h, w
    return "larger than A0: print in pieces", need_w, need_h


def caption(pattern, name):
    """One line printed under the board (ASCII: PDF base fonts)."""
    w, h = board_size_mm(pattern)
    text = (f"{name}: {pattern.type} {pattern.nx} x {pattern.ny} inner corners, square {pattern.size * 1000:g} mm")
    if pattern.type == "charuco":
        text += f", marker {pattern.inner_size * 1000:g} mm, {pattern.dictionary}"
    return text + f"; board {w:.1f} x {h:.1f} mm. Print at 100 % (no fit to page); check a square with a ruler."


def board_image(pattern, dpi):
    """The printed face at ``dpi`` (grey uint8) and the exact pixels per mm it was drawn with."""
    from ..demo.camera import board_texture  # noqa: PLC0415 (the one definition of the printed face)
    px_per_square = max(8, int(round(pattern.size * 1000.0 / MM_PER_INCH * dpi)))
    texture, _ = board_texture(pattern, px_per_square)
    return texture, px_per_square / (pattern.size * 1000.0)


def png_with_dpi(image, dpi):
    """PNG bytes of ``image`` with a pHYs chunk saying ``dpi``."""
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise ValueError("OpenCV could not encode the PNG")
    data = buf.tobytes()
    ppm = int(round(dpi / 0.0254))
    body = b"pHYs" + struct.pack(">IIB", ppm, ppm, 1)
    chunk = struct.pack(">I", 9) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    end_ihdr = 8 + 8 + 13 + 4  # signature, IHDR length+type, IHDR data, CRC
    return data[:end_ihdr] + chunk + data[end_ihdr:]


def _pdf_text(text):
    text = text.encode("ascii", "replace").decode("ascii")
    return text.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)")


def pdf_bytes(image, width_mm, height_mm, sheet_w_mm, sheet_h_mm, lines):
    """A one-page PDF: ``image`` (grey uint8) placed at ``width_mm`` x ``height_mm`` on a sheet of
    ``sheet_w_mm`` x ``sheet_h_mm``, centred above ``lines`` of Helvetica text."""
    W, H = sheet_w_mm * PT_PER_MM, sheet_h_mm * PT_PER_MM
    w, h = width_mm * PT_PER_MM, height_mm * PT_PER_MM
    x = (W - w) / 2.0
    y = max(MARGIN_MM * PT_PER_MM + TEXT_MM * PT_PER_MM, (H - h) / 2.0)
    content = f"q {w:.4f} 0 0 {h:.4f} {x:.4f} {y:.4f} cm /Im1 Do Q\n"
    for i, line in enumerate(lines):
        content += f"BT /F1 8 Tf {MARGIN_MM * PT_PER_MM:.2f} {y - 14 - 11 * i:.2f} Td ({_pdf_text(line)}) Tj ET\n"
    img = np.ascontiguousarray(image, dtype=np.uint8)
    pixels = zlib.compress(img.tobytes(), 9)
    objects = [
        b"<< /Type /Catalog /Pages 2 0 R >>",
        b"<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
        (f"<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {W:.4f} {H:.4f}] /Contents 4 0 R "
         "/Resources << /XObject << /Im1 5 0 R >> /Font << /F1 6 0 R >> >> >>").encode(),
        b"<< /Length %d >>\nstream\n" % len(content) + content.encode() + b"\nendstream",
        (f"<< /Type /XObject /Subtype /Image /Width {img.shape[1]} /Height {img.shape[0]} /ColorSpace /DeviceGray "
         f"/BitsPerComponent 8 /Interpolate false /Filter /FlateDecode /Length {len(pixels)} >>\nstream\n").encode()
        + pixels + b"\nendstream",
        b"<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>",
    ]
    out, offsets = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n"), []
    for i, body in enumerate(objects, 1):
        offsets.append(len(out))
        out += b"%d 0 obj\n" % i + body + b"\nendobj\n"
    xref = len(out)
    out += b"xref\n0 %d\n0000000000 65535 f \n" % (len(objects) + 1)
    out += b"".join(b"%010d 00000 n \n" % o for o in offsets)
    out += b"trailer\n<< /Size %d /Root 1 0 R >>\nstartxref\n%d\n%%%%EOF\n" % (len(objects) + 1, xref)
    return bytes(out)


def write_target(pattern, name, out_dir, dpi=300):
    """Write ``<out_dir>/<name>.pdf`` and ``.png``; returns the reply entry of ``config_tool target``."""
    if not (50 <= dpi <= 1200):
        raise ValueError(f"--dpi must be between 50 and 1200, got {dpi}")
    width_mm, height_mm = board_size_mm(pattern)
    paper, sheet_w, sheet_h = paper_for(width_mm, height_mm)
    image, px_per_mm = board_image(pattern, dpi)
    shown_w, shown_h = image.shape[1] / px_per_mm, image.shape[0] / px_per_mm  # exact printed size
    text = caption(pattern, name)
    os.makedirs(out_dir, exist_ok=True)
    pdf = os.path.join(out_dir, f"{name}.pdf")
    png = os.path.join(out_dir, f"{name}.png")
    atomic_write_bytes(pdf, pdf_bytes(image, shown_w, shown_h, sheet_w, sheet_h, [text, f"paper: {paper}"]))
    strip = np.full((int(TEXT_MM * px_per_mm), image.shape[1]), 255, np.uint8)
    scale = max(0.4, strip.shape[0] / 60.0)
    cv2.putText(strip, text[:int(image.shape[1] / (11 * scale))], (int(2 * px_per_mm), int(strip.shape[0] * 0.6)),
                cv2.FONT_HERSHEY_SIMPLEX, scale, 0, max(1, int(scale)), cv2.LINE_AA)
    real_dpi = px_per_mm * MM_PER_INCH
    atomic_write_bytes(png, png_with_dpi(np.vstack([image, strip]), real_dpi))
    return {"name": name, "type": pattern.type, "pdf": os.path.abspath(pdf), "png": os.path.abspath(png),
            "width_mm": round(shown_w, 3), "height_mm": round(shown_h, 3), "paper": paper,
            "dpi": round(real_dpi, 3), "caption": text}
