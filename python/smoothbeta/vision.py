"""The descriptor bank and images (paper Sec. 5.2, Fig. 4): smoothbeta._core.vision as a module.

Colour images are H x W x 3 ``uint8`` arrays in OpenCV's B, G, R channel order (what
``read_image``, ``cv2.imread`` and the simulated renderer give; reverse an RGB array from PIL or
matplotlib with ``image[..., ::-1]``), saturation images H x W ``float32`` in [0, 1]. Arrays whose
rows lie contiguously in memory (C-contiguous ones and crops of them; read-only ones too) are read
where they lie; other layouts are copied once. Results share the C++ memory: the bank's
responses are an H' x W' x 151 ``float32`` array without a copy.

    bank = FilterBank()                 # 151 filters; FilterBank(features=[...]) for a subset
    responses = bank.compute(image)     # H x W x 151, bit for bit `smoothbeta features`
    pool = ImagePool(model, standardization, stride=4).compute(image)
    mean = model.posterior(pool.features).mean()
    grasp_map = pool.grid(mean)         # grid_rows x grid_cols
    choices = ask_image(session, image, count=1, stride=2)   # a session's next pixel(s)

Beyond the paper, RGB-D views: depth images are H x W ``float32`` arrays (NaN where missing).

    depth = read_depth("pcd0100d.tiff")             # or a .npy file
    rgbd = FilterBank(feature_set="rgbd")           # 453: saturation, value:, height: filters
    responses = rgbd.compute(image, depth=depth)
    height = table_height(depth)                    # above the fitted table, the height: plane
    mask = segment_object(image, depth)             # the object's pixels; mask_centroid(mask)
"""

from smoothbeta import _core

_module = _core.vision
__doc__ = (__doc__ or "") + "\n" + (_module.__doc__ or "")
__all__ = sorted(name for name in dir(_module) if not name.startswith("_"))
globals().update({name: getattr(_module, name) for name in __all__})
# The classes' __module__ names this module (set where they are bound), since the compiled
# submodule cannot be imported by its dotted name: pickle finds them here.

del _module
