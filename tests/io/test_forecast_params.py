"""The forecast's node parameters: an inconsistent bin width is a clear error."""

import pytest

from rocking_monitor.io import params as table


def test_a_node_width_that_is_not_a_multiple_names_both_parameters():
    node = table.node_values({'forecast_dt': 0.12})
    with pytest.raises(table.ConfigError, match=r'parameter forecast_dt \(0.12 s\) must be a '
                       r'whole multiple of forecast_dt_min \(0.05 s\)'):
        table.forecast_settings(node)
