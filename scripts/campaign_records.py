"""The reference campaign's records (dem_reference/campaign/NAME.json), read the one way the
figure scripts share: the overrides a run was started with, and the condition it samples."""
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CAMPAIGN = ROOT / "dem_reference/campaign"


def compared_records():
    """Every campaign record with a recorded comparison, by run name, in name order."""
    records = {}
    for path in sorted(CAMPAIGN.glob("*.json")):
        record = json.loads(path.read_text())
        if "compare" in record:
            records[record["name"]] = record
    return records


def setting(record, key, default=None):
    """The value a run's overrides give `key` (a float), or `default`."""
    for s in record["set"]:
        k, _, v = s.partition("=")
        if k == key:
            return float(v)
    return default


def condition_of(record, also_ignore=()):
    """The condition a run samples: its case and overrides but the fill's seed (and any key of
    `also_ignore`)."""
    ignored = tuple(k + "=" for k in ("dem.seed", *also_ignore))
    return " ".join([record["case"], *sorted(s for s in record["set"] if not s.startswith(ignored))])
