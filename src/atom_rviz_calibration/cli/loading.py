"""What calibrate and evaluate read before they compute: the dataset and the ground truth.

Every failure is an :class:`AtomError` whose message names the flag and the file, so the commands
answer bad input with one line and exit 2.
"""
import os

from ..config import IMAGE_MODALITIES
from ..dataset import load_dataset, load_sensor_data
from ..errors import DatasetError
from ..optim import load_truth
from ..optim.export import load_truth_params

__all__ = ["read_dataset", "read_truth", "read_truth_params"]


def read_dataset(path, flag="-json", intrinsics=False):
    """``(dataset dict, folder, load_data)`` of the dataset file at ``path``.

    ``load_data(collection, sensor)`` reads one side file (see :func:`dataset.load_sensor_data`).
    With ``intrinsics`` every camera that has data in a collection must carry its camera_info.

    Raises
    ------
    DatasetError
        Not a file, unreadable, not JSON, or malformed (the key at fault named).
    """
    if not isinstance(path, str) or not path or "\x00" in path or not os.path.isfile(path):
        raise DatasetError(f"{flag}: dataset file {path!r} does not exist")
    dataset = load_dataset(path)
    if intrinsics:
        used = {s for c in dataset["collections"].values() for s in c.get("data", {})}
        for name, sensor in dataset["sensors"].items():
            if sensor.get("modality") in IMAGE_MODALITIES and name in used and not sensor.get("camera_info"):
                raise DatasetError(f"{path}: sensors.{name}.camera_info: missing (a camera with recorded data "
                                   "needs its intrinsics)")
    folder = os.path.dirname(os.path.abspath(path))

    def load_data(ckey, sensor):
        return load_sensor_data(folder, dataset, ckey, sensor)
    return dataset, folder, load_data


def read_truth(path, dataset, flag="-gt"):
    """The true atomic transforms ``{sensor: (4, 4)}`` from a URDF / xacro or a ground_truth.json.

    Raises
    ------
    DatasetError
        Missing, unreadable or malformed file (naming the flag and the file).
    """
    return _truth(load_truth, path, dataset, flag)


def read_truth_params(path, dataset, flag="-gt"):
    """The truth of the calibrated joints and additional transforms (see
    :func:`optim.export.load_truth_params`); failures as :func:`read_truth`."""
    return _truth(load_truth_params, path, dataset, flag)


def _truth(loader, path, dataset, flag):
    if not isinstance(path, str) or not path or "\x00" in path or not os.path.isfile(path):
        raise DatasetError(f"{flag}: ground truth file {path!r} does not exist")
    try:
        return loader(path, dataset)
    except DatasetError as exc:
        raise DatasetError(f"{flag}: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{flag}: cannot read ground truth '{path}': {exc}") from None
    except (AttributeError, KeyError, TypeError, ValueError, IndexError, RecursionError) as exc:
        raise DatasetError(f"{flag}: ground truth '{path}' is malformed: expected {{\"sensors\": {{name: "
                           f"{{\"trans\": [x, y, z], \"quat\": [x, y, z, w]}}}}}} or a URDF "
                           f"({type(exc).__name__}: {str(exc)[:120]})") from None
