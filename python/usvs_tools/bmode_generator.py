"""A B-mode generator independent of ``src/SpeckleSimulator.cpp``, with exact truth.

It shares no code and no model with the C++ simulator, so that the contour's accuracy on its
images says how it does on images it was not tuned on:

============================  =============================================  =====================================
                              this generator                                 SpeckleSimulator.cpp
============================  =============================================  =====================================
scatterers                    point scatterers at continuous uniform         complex Gaussian amplitude on every
                              positions, Poisson count (``density`` per      voxel of a grid (fully developed
                              resolution cell), real Gaussian amplitudes     speckle)
pulse                         Hann-windowed tone burst, 5 MHz, 3 cycles      Gaussian envelope, 7.5 MHz, 60 %
                              (-6 dB fractional bandwidth 0.67, side lobes;  fractional bandwidth (axial FWHM
                              envelope FWHM 0.23 mm)                         0.15 mm)
lateral beam (two-way)        sinc² with its side lobes, first zero 0.75 mm  Gaussian, FWHM 0.5 mm at every depth
                              at the 22 mm focus, growing away from it as
                              in a focused beam; peak ∝ 1 / width (focal
                              gain)
elevation                     none (2D)                                      Gaussian slice thickness 1 mm
RF, envelope                  real RF line per image column, envelope by     complex (analytic) field convolved
                              Hilbert transform along depth (numpy FFT),     directly, power per voxel
                              averaged over each pixel's depth
gain                          TGC-free attenuation 1.2 dB/cm round trip      0.5 dB/cm/MHz one way, 90 % undone
                                                                             by a TGC
noise                         white RF noise -38 dB under the tissue's       per-frame grey-level noise in the
                              echo at the focus (band-limited by the pulse)  loop
display                       60 dB range, 12 dB headroom over the tissue    50 dB linear map, 18 dB headroom
                              at the focus, gamma 1.4 grey map
============================  =============================================  =====================================

Lengths are in mm, image coordinates in pixels: column u at lateral x = (u - (W - 1) / 2) · p and row
v at depth z = v · p (the contract's convention). Objects are star-shaped curves r(θ) about a centre:
ellipse, rotated ellipse, a lobed curve, an egg. Their truth is exact: the area and centroid from the
polar integrals of r(θ) (spectrally exact for these smooth periodic curves), and a fractional coverage
mask from a dense polygon of the curve (exact along the rows, ``SUBROWS`` sub-rows per pixel).

Every image is a pure function of its parameters and seed (``numpy.random.default_rng``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
#: Any floating-point array, as arguments.
Floats = NDArray[np.floating[Any]]
#: Sub-rows per pixel of the coverage masks; along a row coverage is exact.
SUBROWS = 16
#: Vertices of the dense polygon of an analytic curve (truth masks).
TRUTH_VERTICES = 2048
#: The object shapes this generator draws.
SHAPES = ("ellipse", "rotated_ellipse", "lobed", "egg")
#: Object echogenicity relative to the tissue [dB]; anechoic: no scatterer inside.
CONTRASTS_DB = {"hypoechoic": -15.0, "anechoic": -math.inf, "bright": 10.0}


@dataclass(frozen=True)
class Scanner:
    """The acquisition and display models (module docstring); lengths in mm."""

    centre_frequency_mhz: float = 5.0
    cycles: float = 3.0  # length of the Hann-windowed burst
    speed_of_sound_m_s: float = 1540.0
    focal_depth_mm: float = 22.0
    focal_width_mm: float = 0.75  # first zero of the two-way sinc² beam at the focus
    depth_of_field_mm: float = 11.0  # depth offset from the focus where the beam width grows by √2
    density: float = 5.0  # scatterers per resolution cell (-6 dB axial × lateral width at the focus)
    attenuation_db_cm: float = 1.2  # round trip, no TGC
    noise_db: float = -38.0  # RF noise power against the tissue's mean echo power at the focus
    dynamic_range_db: float = 60.0
    headroom_db: float = 12.0  # white: this far above the tissue's mean echo power at the focus
    gamma: float = 1.4  # grey = 255 · t^gamma, t in 0..1 across the dynamic range
    rf_sample_mm: float = 0.025  # RF sampling along depth, at most (31 MHz at 1540 m/s)
    lateral_grid_mm: float = 0.1  # grid of the scatterers' lateral positions in the beam's filter, at most
    margin_mm: float = 3.0  # scatterers this far beyond the image's sides and bottom

    @property
    def wavelength_depth_mm(self) -> float:
        """Period of the RF along depth: c / (2 f0) (round trip)."""
        return self.speed_of_sound_m_s / (2.0 * self.centre_frequency_mhz * 1e6) * 1e3

    def beam_width_mm(self, depth_mm: Floats) -> FloatArray:
        """First zero of the two-way sinc² beam at each depth [mm]."""
        d = (depth_mm - self.focal_depth_mm) / self.depth_of_field_mm
        return np.asarray(self.focal_width_mm * np.sqrt(1.0 + d * d), dtype=np.float64)

    def pulse(self, dz_mm: float) -> FloatArray:
        """The RF pulse along depth (Hann window × cosine) sampled every dz_mm, centred on its middle sample."""
        lam = self.wavelength_depth_mm
        length = self.cycles * lam
        half = int(math.ceil(0.5 * length / dz_mm))
        z = np.arange(-half, half + 1) * dz_mm
        window = np.where(np.abs(z) < 0.5 * length, np.cos(math.pi * z / length) ** 2, 0.0)
        return np.asarray(window * np.cos(2.0 * math.pi * z / lam), dtype=np.float64)

    def baseband_pulse(self, dz_mm: float) -> NDArray[np.complex128]:
        """The pulse's analytic signal p + i·H(p) (Hilbert transform by FFT) brought to baseband,
        (p + iHp) · exp(-2πi z / λ), sampled every dz_mm, centred on its middle sample. It is computed
        at a quarter of dz_mm and decimated."""
        fine = 4
        p = self.pulse(dz_mm / fine)
        half = (len(p) // 2) // fine * fine
        n = 8 * len(p)
        spectrum = np.fft.fft(p, n)
        spectrum[1 : (n + 1) // 2] *= 2.0
        spectrum[(n + 1) // 2 + (n % 2 == 0) :] = 0.0
        analytic = np.fft.ifft(spectrum)[: len(p)]
        mid = len(p) // 2
        z = (np.arange(len(p)) - mid) * (dz_mm / fine)
        baseband = analytic * np.exp(-2j * math.pi * z / self.wavelength_depth_mm)
        return np.asarray(baseband[mid - half : mid + half + 1 : fine], dtype=np.complex128)

    def axial_fwhm_mm(self) -> float:
        """-6 dB (half amplitude) width of the pulse's Hann envelope [mm]."""
        return 0.5 * self.cycles * self.wavelength_depth_mm

    def lateral_fwhm_mm(self) -> float:
        """-6 dB width of the two-way sinc² beam at the focus [mm] (sinc²(x) = 1/2 at x = 0.4429)."""
        return 2.0 * 0.44295 * self.focal_width_mm


@dataclass(frozen=True)
class Shape:
    """A star-shaped curve about centre_mm = (x, z): r(θ) in the object's frame, turned by rotation_rad.

    kind: ellipse (a, b), rotated_ellipse (a, b, rotation), lobed (r = a (1 + amp cos(lobes θ))),
    egg (the ellipse's r(θ) · (1 + egg_k cos θ), blunt end towards +x')."""

    kind: str
    centre_mm: tuple[float, float]
    a_mm: float
    b_mm: float
    rotation_rad: float = 0.0
    lobes: int = 4
    lobe_amplitude: float = 0.18
    egg_k: float = 0.2

    def radius(self, theta: Floats) -> FloatArray:
        """r(θ) [mm], θ in the object's frame."""
        if self.kind == "lobed":
            return np.asarray(self.a_mm * (1.0 + self.lobe_amplitude * np.cos(self.lobes * theta)), dtype=np.float64)
        r = self.a_mm * self.b_mm / np.hypot(self.b_mm * np.cos(theta), self.a_mm * np.sin(theta))
        if self.kind == "egg":
            r = r * (1.0 + self.egg_k * np.cos(theta))
        return np.asarray(r, dtype=np.float64)

    def contains(self, x_mm: Floats, z_mm: Floats) -> NDArray[np.bool_]:
        """Whether each point (x, z) [mm] lies inside the curve."""
        dx, dz = x_mm - self.centre_mm[0], z_mm - self.centre_mm[1]
        theta = np.arctan2(dz, dx) - self.rotation_rad
        return np.asarray(dx * dx + dz * dz <= self.radius(theta) ** 2)

    def polygon_mm(self, vertices: int = TRUTH_VERTICES) -> FloatArray:
        """(vertices, 2) points (x, z) [mm] of the curve, counter-clockwise in (x, z)."""
        theta = np.arange(vertices) * (2.0 * math.pi / vertices)
        r = self.radius(theta)
        c, s = math.cos(self.rotation_rad), math.sin(self.rotation_rad)
        x, z = r * np.cos(theta), r * np.sin(theta)
        return np.stack([self.centre_mm[0] + c * x - s * z, self.centre_mm[1] + s * x + c * z], axis=1)

    def area_centroid_mm(self, samples: int = 4096) -> tuple[float, tuple[float, float]]:
        """Exact area [mm²] and centroid (x, z) [mm]: A = ½∮r² dθ, A·c = ⅓∮r³ (cos θ, sin θ) dθ
        (the trapezoid rule is spectrally exact for a smooth periodic r)."""
        theta = np.arange(samples) * (2.0 * math.pi / samples)
        r = self.radius(theta)
        dtheta = 2.0 * math.pi / samples
        area = 0.5 * float(np.sum(r**2)) * dtheta
        cx = float(np.sum(r**3 * np.cos(theta))) * dtheta / (3.0 * area)
        cz = float(np.sum(r**3 * np.sin(theta))) * dtheta / (3.0 * area)
        c, s = math.cos(self.rotation_rad), math.sin(self.rotation_rad)
        return area, (self.centre_mm[0] + c * cx - s * cz, self.centre_mm[1] + s * cx + c * cz)


@dataclass
class BModeImage:
    """One generated image and its exact truth, in pixels (u right, v down)."""

    grey: NDArray[np.uint8]
    pixel_mm: float
    shape: Shape
    contrast_db: float
    coverage: FloatArray  # fraction of each pixel inside the object
    area_px: float
    centroid_px: tuple[float, float]  # (u, v)
    polygon_px: FloatArray = field(repr=False)  # the dense truth polygon (u, v)

    @property
    def mean_radius_px(self) -> float:
        """Radius of the circle of the same area [px]."""
        return math.sqrt(self.area_px / math.pi)


def fast_length(n: int) -> int:
    """The least 2^a 3^b 5^c >= n: a length numpy's FFT does fast."""
    best = 1 << int(math.ceil(math.log2(max(n, 1))))
    p5 = 1
    while p5 < best:
        p35 = p5
        while p35 < best:
            m = p35
            while m < n:
                m *= 2
            best = min(best, m)
            p35 *= 3
        p5 *= 5
    return best


def mm_to_px(points_mm: FloatArray, width: int, pixel_mm: float) -> FloatArray:
    """(x, z) [mm] to (u, v) [px]."""
    return np.stack([points_mm[:, 0] / pixel_mm + 0.5 * (width - 1), points_mm[:, 1] / pixel_mm], axis=1)


def polygon_coverage(polygon_px: FloatArray, height: int, width: int, subrows: int = SUBROWS) -> FloatArray:
    """Fraction of each pixel inside a simple closed polygon (u, v) [px]; pixel (u, v) spans
    [u - ½, u + ½] × [v - ½, v + ½]. Each of `subrows` rows per pixel crosses the polygon's edges;
    along a row the covered length of every pixel is exact (signed edge crossings: nonzero rule)."""
    p0 = polygon_px
    p1 = np.roll(polygon_px, -1, axis=0)
    y0, y1 = p0[:, 1], p1[:, 1]
    ylo, yhi = np.minimum(y0, y1), np.maximum(y0, y1)
    # Sub-row r lies at y_r = (r + ½) / subrows - ½; an edge crosses the sub-rows with ylo <= y_r < yhi.
    rlo = np.ceil((ylo + 0.5) * subrows - 0.5).astype(np.int64)
    rhi = np.ceil((yhi + 0.5) * subrows - 0.5).astype(np.int64)
    rlo, rhi = np.clip(rlo, 0, height * subrows), np.clip(rhi, 0, height * subrows)
    count = np.maximum(rhi - rlo, 0)
    edge = np.repeat(np.arange(len(p0)), count)
    r = np.repeat(rlo, count) + (np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count))
    y = (r + 0.5) / subrows - 0.5
    t = (y - y0[edge]) / (y1[edge] - y0[edge])
    x = p0[edge, 0] + t * (p1[edge, 0] - p0[edge, 0])
    sign = np.where(y1[edge] > y0[edge], 1.0, -1.0)
    # The inside indicator along a row is ±Σ sign · H(x - x_e), so a pixel's covered length is
    # ∓Σ sign · F(x_e) with F(x)[u] = clip(x - (u - ½), 0, 1): 1 left of column k = floor(x + ½),
    # the fraction x + ½ - k at k, 0 beyond (a step from a difference array plus a point term).
    k = np.floor(x + 0.5).astype(np.int64)
    frac = x + 0.5 - k
    row = r // subrows
    step = np.zeros((height, width + 1))
    np.add.at(step, (row, np.zeros_like(k)), sign)
    np.add.at(step, (row, np.clip(k, 0, width)), -sign)
    cover = np.cumsum(step[:, :width], axis=1)
    on_image = (k >= 0) & (k < width)
    np.add.at(cover, (row[on_image], k[on_image]), sign[on_image] * frac[on_image])
    if cover.sum() < 0:  # the polygon's orientation
        cover = -cover
    return np.asarray(np.clip(cover / subrows, 0.0, 1.0), dtype=np.float64)


def polygon_area(polygon: FloatArray) -> float:
    """Signed shoelace area (positive counter-clockwise in (u, v) as plotted with v up)."""
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def polygon_centroid(polygon: FloatArray) -> tuple[float, float]:
    """Centroid of a simple polygon's region (Green's formula)."""
    x, y = polygon[:, 0], polygon[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    a = 0.5 * float(np.sum(cross))
    return float(np.sum((x + xn) * cross)) / (6.0 * a), float(np.sum((y + yn) * cross)) / (6.0 * a)


def dice(polygon_a: FloatArray, polygon_b: FloatArray, refine: int = 4) -> float:
    """Dice overlap 2|A∩B| / (|A| + |B|) of two polygons (u, v) [px], from their coverage masks on a
    grid `refine` times finer than the pixels (so that the overlap within a pixel is resolved), over
    the bounding box of both."""
    both = np.concatenate([polygon_a, polygon_b])
    lo = np.floor(both.min(axis=0)) - 1.0
    hi = np.ceil(both.max(axis=0)) + 1.0
    width, height = (int(n) for n in (hi - lo) * refine)

    def fine(polygon: FloatArray) -> FloatArray:
        return polygon_coverage(refine * (polygon - lo) - 0.5, height, width, subrows=refine)

    a, b = fine(polygon_a), fine(polygon_b)
    return 2.0 * float(np.minimum(a, b).sum()) / float(a.sum() + b.sum())


def mask_dice(mask: NDArray[np.bool_], coverage: FloatArray) -> float:
    """Dice of a binary pixel mask against a coverage mask (their overlap is exactly Σ mask · coverage)."""
    return 2.0 * float((mask * coverage).sum()) / float(mask.sum() + coverage.sum())


def generate(
    shape: Shape,
    contrast_db: float,
    pixel_mm: float,
    size_px: tuple[int, int],
    seed: int,
    scanner: Scanner | None = None,
) -> BModeImage:
    """One B-mode image of `shape` (echogenicity contrast_db against the tissue, -inf: anechoic)
    on a width × height = size_px grid of pixel_mm pixels, and its truth.

    One RF line per image column. The echo of a scatterer of amplitude a at (x_i, z_i) on the line
    at x is a · g(z) · sinc²((x - x_i) / w(z)) · p(z - z_i), g the focal gain w0 / w and the
    attenuation. The lines' analytic signals are summed in baseband (scatterer phasors a·e^(-2πi z_i/λ)
    shared linearly between grid nodes, the beam applied per depth by FFT along x, the baseband pulse
    by FFT along depth); the RF is their real part, the envelope its Hilbert transform's modulus."""
    sc = scanner or Scanner()
    width, height = size_px
    rng = np.random.default_rng(seed)
    lam = sc.wavelength_depth_mm
    # Depth grid: `sub` RF samples per pixel row, sample n at z = (n - pad + ½) dz - pixel / 2.
    sub = max(1, int(math.ceil(pixel_mm / sc.rf_sample_mm)))
    dz = pixel_mm / sub
    pb = sc.baseband_pulse(dz)
    half_pulse = len(pb) // 2
    pad = half_pulse + 1
    n_rows = height * sub + 2 * pad
    z_first = (0.5 - pad) * dz - 0.5 * pixel_mm
    z = z_first + np.arange(n_rows) * dz
    # Lateral grid: `lsub` nodes per column, node 0 `margin` nodes left of the first line.
    lsub = max(1, int(math.ceil(pixel_mm / sc.lateral_grid_mm)))
    dx = pixel_mm / lsub
    margin = int(math.ceil(sc.margin_mm / dx))
    n_cols = (width - 1) * lsub + 1 + 2 * margin
    x_first = -0.5 * (width - 1) * pixel_mm - margin * dx

    # Scatterers: Poisson count, uniform positions, Gaussian amplitudes scaled inside the object.
    cell = sc.axial_fwhm_mm() * sc.lateral_fwhm_mm()
    x_lo, x_hi = x_first, x_first + (n_cols - 1) * dx
    z_lo, z_hi = z[0], z[-1]
    count = int(rng.poisson(sc.density * (x_hi - x_lo) * (z_hi - z_lo) / cell))
    xs = rng.uniform(x_lo, x_hi, count)
    zs = rng.uniform(z_lo, z_hi, count)
    amp = rng.standard_normal(count)
    inside = shape.contains(xs, zs)
    amp = np.where(inside, amp * (0.0 if math.isinf(contrast_db) else 10.0 ** (contrast_db / 20.0)), amp)
    phasor = amp * np.exp(-2j * math.pi * zs / lam)

    # Bilinear deposit on the (depth, lateral) grid.
    fz, fx = (zs - z_first) / dz, (xs - x_first) / dx
    k0 = np.minimum(np.floor(fz).astype(np.int64), n_rows - 2)
    j0 = np.minimum(np.floor(fx).astype(np.int64), n_cols - 2)
    tz, tx = fz - k0, fx - j0
    grid = np.zeros(n_rows * n_cols, dtype=np.complex128)
    for dk, dj, wgt in ((0, 0, (1 - tz) * (1 - tx)), (0, 1, (1 - tz) * tx), (1, 0, tz * (1 - tx)), (1, 1, tz * tx)):
        index = (k0 + dk) * n_cols + j0 + dj
        grid += np.bincount(index, (phasor * wgt).real, n_rows * n_cols) + 1j * np.bincount(
            index, (phasor * wgt).imag, n_rows * n_cols
        )
    field_ = grid.reshape(n_rows, n_cols)

    # The beam along x, per depth: the DFT of sinc²(j dx / w) is (w / dx) · tri(w k); zero padding of
    # `margin` nodes on each side keeps the circular convolution's wrap below the beam's far tails.
    n_x = fast_length(n_cols + 2 * margin)
    k = np.fft.fftfreq(n_x, dx)
    w = sc.beam_width_mm(z)[:, None]
    gain = (sc.focal_width_mm / w) * 10.0 ** (-sc.attenuation_db_cm * 0.1 * np.maximum(z, 0.0)[:, None] / 20.0)
    beam = gain * (w / dx) * np.maximum(1.0 - np.abs(w * k[None, :]), 0.0)
    lines = np.fft.ifft(np.fft.fft(field_, n_x, axis=1) * beam, axis=1)[
        :, margin : margin + (width - 1) * lsub + 1 : lsub
    ]

    # The tissue's mean echo power at the focus: density per mm² · ∫ beam² dx · Σ|pb|² dz, where
    # ∫ sinc⁴(x / w0) dx = 2 w0 / 3; with that, RF noise noise_db under it (white per sample, then
    # through the pulse's band).
    pulse_energy = float(np.sum(np.abs(pb) ** 2))
    att_focus = 10.0 ** (-sc.attenuation_db_cm * 0.1 * sc.focal_depth_mm / 10.0)
    tissue_power = sc.density / cell * (2.0 / 3.0) * sc.focal_width_mm * pulse_energy * dz * att_focus
    sigma = math.sqrt(tissue_power * 10.0 ** (sc.noise_db / 10.0) / pulse_energy / 2.0)
    lines = lines + sigma * (rng.standard_normal(lines.shape) + 1j * rng.standard_normal(lines.shape))

    # The baseband pulse along depth (FFT), then the RF lines, their Hilbert transform and envelope.
    n_z = fast_length(n_rows + len(pb))
    kernel = np.zeros(n_z, dtype=np.complex128)
    kernel[: half_pulse + 1] = pb[half_pulse:]
    kernel[n_z - half_pulse :] = pb[:half_pulse]
    baseband = np.fft.ifft(np.fft.fft(lines, n_z, axis=0) * np.fft.fft(kernel)[:, None], axis=0)[:n_rows]
    rf = (baseband * np.exp(2j * math.pi * z / lam)[:, None]).real
    spectrum = np.fft.fft(rf, n_z, axis=0)
    spectrum[1 : n_z // 2] *= 2.0
    spectrum[n_z // 2 + 1 :] = 0.0
    envelope = np.abs(np.fft.ifft(spectrum, axis=0)[pad : pad + height * sub])
    envelope = envelope.reshape(height, sub, width).mean(axis=1)

    level_db = 20.0 * np.log10(np.maximum(envelope, 1e-30)) - 10.0 * math.log10(tissue_power)
    t_disp = np.clip((level_db - sc.headroom_db + sc.dynamic_range_db) / sc.dynamic_range_db, 0.0, 1.0)
    grey = np.round(255.0 * t_disp**sc.gamma).astype(np.uint8)

    polygon = mm_to_px(shape.polygon_mm(), width, pixel_mm)
    area_mm2, (cx, cz) = shape.area_centroid_mm()
    return BModeImage(
        grey=grey,
        pixel_mm=pixel_mm,
        shape=shape,
        contrast_db=contrast_db,
        coverage=polygon_coverage(polygon, height, width),
        area_px=area_mm2 / pixel_mm**2,
        centroid_px=(cx / pixel_mm + 0.5 * (width - 1), cz / pixel_mm),
        polygon_px=polygon,
    )


#: Image size [px] per pixel size [mm]: a field of about 48 × 45 mm.
SIZES_PX = {0.1: (480, 448), 0.2: (240, 224), 0.3: (160, 150)}


def random_shape(kind: str, rng: np.random.Generator) -> Shape:
    """An object of `kind` with a random pose and size (equivalent radius 4-7 mm), centred within
    ±7 mm laterally and 17-28 mm deep, so that a seed circle 1.4 times its size still fits a
    48 × 45 mm field."""
    r = float(rng.uniform(4.0, 7.0))
    elong = float(rng.uniform(1.2, 1.6))
    centre = (float(rng.uniform(-7.0, 7.0)), float(rng.uniform(17.0, 28.0)))
    if kind == "ellipse":
        shape = Shape("ellipse", centre, r * math.sqrt(elong), r / math.sqrt(elong))
    elif kind == "rotated_ellipse":
        rot = float(rng.uniform(0.3, 1.3)) * float(rng.choice([-1.0, 1.0]))
        shape = Shape("rotated_ellipse", centre, r * math.sqrt(elong), r / math.sqrt(elong), rotation_rad=rot)
    elif kind == "lobed":
        lobes = int(rng.choice([3, 4, 5]))
        shape = Shape(
            "lobed", centre, r, r, float(rng.uniform(-math.pi, math.pi)), lobes, float(rng.uniform(0.12, 0.2))
        )
    elif kind == "egg":
        rot = float(rng.uniform(-math.pi, math.pi))
        shape = Shape("egg", centre, r * 1.15, r / 1.15, rot, egg_k=float(rng.uniform(0.15, 0.25)))
    else:
        raise ValueError(f"unknown shape {kind!r}: one of {', '.join(SHAPES)}")
    # Scale to the drawn equivalent radius exactly.
    area, _ = shape.area_centroid_mm()
    scale = r / math.sqrt(area / math.pi)
    return replace(shape, a_mm=shape.a_mm * scale, b_mm=shape.b_mm * scale)


def case_image(kind: str, contrast: str, pixel_mm: float, index: int, scanner: Scanner | None = None) -> BModeImage:
    """Image `index` of a case (shape kind, contrast name of CONTRASTS_DB, pixel size of SIZES_PX):
    its seed depends on all four, so every case draws its own poses and speckle."""
    key = (SHAPES.index(kind), list(CONTRASTS_DB).index(contrast), int(round(pixel_mm * 1000)), index)
    rng = np.random.default_rng(np.random.SeedSequence([16, *key]))
    shape = random_shape(kind, rng)
    seed = int(rng.integers(2**31))
    return generate(shape, CONTRASTS_DB[contrast], pixel_mm, SIZES_PX[pixel_mm], seed, scanner)
