"""The one exception family clshade raises for user mistakes."""


class ClshadeError(Exception):
    """Base class of every error clshade reports to a user (one line, no traceback)."""


class SceneError(ClshadeError):
    """A scene file or scene value is invalid. The message starts with the file name and names the key."""


class DeviceError(ClshadeError):
    """No usable OpenCL device, or the chosen device cannot run the requested variant."""


class UsageError(ClshadeError, ValueError):
    """An option value or combination the API refuses (a crop outside the image, an unknown dtype, min_ssim out
    of range, images of different sizes to compare). Also a ValueError, as Python code expects of bad values."""
