"""`tagland board --out FILE.pdf|.png [--dpi N] [--board FILE]`: a printable board at true scale."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer


def register(app: typer.Typer) -> None:
    app.command("board")(board)


def board(
    out: Path = typer.Option(..., "--out", help="Output file: .pdf (vector) or .png (raster)."),
    dpi: float = typer.Option(100.0, "--dpi", min=1.0, max=1200.0, help="PNG resolution, dots per inch."),
    board_file: Optional[Path] = typer.Option(None, "--board", help="Board file (TOML/JSON); default board if omitted."),
) -> None:
    """Draw the landing board (default: 3 m x 1 m, tag36h11 ids 0 and 1) for printing."""
    from tagland.vision.board import default_board, load_board
    from tagland.vision.board_drawing import draw_board

    b = load_board(board_file) if board_file is not None else default_board()
    path = draw_board(b, out, dpi)
    typer.echo(f"wrote {path} ({b.length_m:g} m x {b.width_m:g} m, tags {', '.join(map(str, b.ids))})")
