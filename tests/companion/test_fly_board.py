"""`tagland fly --board FILE`: the board the camera looks for is also the one the deck pilot confirms a track with
(its other tags where the file puts them), not the default board's geometry."""

from tagland.companion.fly import _pilot_for
from tagland.config.fly import FlyConfig
from tagland.config.vision import BoardConfig


def test_the_board_file_reaches_the_deck_pilots_confirmation(tmp_path):
    board = tmp_path / "board.toml"
    board.write_text('length_m = 2.0\nwidth_m = 1.0\n[[tags]]\nid = 7\nsize_m = 0.4\ncenter = [0.0, 0.0]\n'
                     '[[tags]]\nid = 9\nsize_m = 0.12\ncenter = [0.6, 0.0]\n')
    cfg = FlyConfig(connect="udpin://127.0.0.1:14540", camera="0", board=str(board))
    pilot = _pilot_for(cfg, None)
    b = pilot.config.deck.board
    assert [(t.id, t.size_m, tuple(t.center)) for t in b.tags] == [(7, 0.4, (0.0, 0.0)), (9, 0.12, (0.6, 0.0))]
    assert _pilot_for(cfg.model_copy(update={"board": None}), 0.08).config.deck.board == BoardConfig()
    assert _pilot_for(cfg, 0.08).config.thrust.min_thrust == 0.08  # the touchdown thrust still set beside it
