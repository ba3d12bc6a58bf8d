//! Thin pyo3 binding of `sesp-core`: converts arrays, releases the GIL, maps errors.
//! It holds no physics; every computation is a call into the core.

/// mimalloc for every allocation of the extension: the contact search allocates small
/// vectors per pair and the SODA table megabytes per call; glibc's malloc returned those
/// pages to the OS after each call and faulted them in again (decisions.md).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use numpy::ndarray::{Array1, Array2};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use sesp_core::analysis;
use sesp_core::dynamics::Relaxer;
use sesp_core::geometry::{self, PeriodicBox, Pose, Shape, ShapeKind};
use sesp_core::rigidity::ContactBar;
use sesp_core::sampling::{self, Keep, PairwiseSpec, Sampler};
use sesp_core::SespError;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

static ERRORS: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// Raises the Python exception class `name` from `sesp.errors` with `msg`.
fn raise(py: Python<'_>, name: &str, msg: String) -> PyErr {
    let module = ERRORS.get_or_try_init(py, || py.import("sesp.errors").map(|m| m.unbind()));
    match module.and_then(|m| m.bind(py).getattr(name)) {
        Ok(cls) => PyErr::from_value(
            cls.call1((msg,))
                .unwrap_or_else(|e| e.into_value(py).into_bound(py).into_any()),
        ),
        Err(e) => e,
    }
}

fn to_py(py: Python<'_>, e: SespError) -> PyErr {
    match e {
        SespError::InvalidParameter { .. } => raise(py, "ParameterError", e.to_string()),
        SespError::BoxTooSmall { .. } => raise(py, "BoxTooSmallError", e.to_string()),
        SespError::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
    }
}

/// Runs `f` without the GIL and with panics turned into `sesp.errors.InternalError`.
fn guarded<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, SespError> + Send,
) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py(py, e)),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(raise(
                py,
                "InternalError",
                format!("sesp-core failed unexpectedly (please report): {msg}"),
            ))
        }
    }
}

fn param(
    py: Python<'_>,
    name: &'static str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> PyErr {
    to_py(py, SespError::invalid(name, value, allowed))
}

/// Reads an (N, 3) float64 array of poses.
fn poses(
    py: Python<'_>,
    name: &'static str,
    arr: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<Pose>> {
    let shape = arr.shape();
    if shape[1] != 3 {
        return Err(param(
            py,
            name,
            format!("array of shape {shape:?}"),
            "an (N, 3) array of (x, y, angle)",
        ));
    }
    // A C-ordered array (what the Python side passes) is read as one flat slice.
    if let Ok(flat) = arr.as_slice() {
        return Ok(flat
            .chunks_exact(3)
            .map(|r| Pose::new(r[0], r[1], r[2]))
            .collect());
    }
    let v = arr.as_array();
    Ok(v.rows()
        .into_iter()
        .map(|r| Pose::new(r[0], r[1], r[2]))
        .collect())
}

/// Reads an (N, 2) float64 array of points or vectors.
fn points(
    py: Python<'_>,
    name: &'static str,
    arr: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<[f64; 2]>> {
    let shape = arr.shape();
    if shape[1] != 2 {
        return Err(param(
            py,
            name,
            format!("array of shape {shape:?}"),
            "an (N, 2) array",
        ));
    }
    Ok(arr
        .as_array()
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1]])
        .collect())
}

fn pbox(py: Python<'_>, b: Option<(f64, f64)>) -> PyResult<Option<PeriodicBox>> {
    b.map(|(lx, ly)| PeriodicBox::new(lx, ly).map_err(|e| to_py(py, e)))
        .transpose()
}

/// A particle shape (native). The Python class `sesp.Shape` wraps it.
#[pyclass(name = "NativeShape", module = "sesp._sesp", frozen)]
struct PyShape {
    inner: Arc<Shape>,
}

#[pymethods]
impl PyShape {
    /// A SeSP (see `sesp.Shape.sesp`).
    #[staticmethod]
    #[pyo3(signature = (n, psi, thickness, m=None, aspect=1.0, tolerance=None))]
    fn sesp(
        py: Python<'_>,
        n: f64,
        psi: f64,
        thickness: f64,
        m: Option<f64>,
        aspect: f64,
        tolerance: Option<f64>,
    ) -> PyResult<Self> {
        // watched: the finest tolerance at the largest thickness builds for seconds
        let s = watched(py, None, |mon| {
            Shape::sesp_watched(n, psi, thickness, m, aspect, tolerance, mon)
        })?;
        Ok(PyShape { inner: Arc::new(s) })
    }

    /// A disk of `radius` centred on the origin.
    #[staticmethod]
    fn disk(py: Python<'_>, radius: f64) -> PyResult<Self> {
        Ok(PyShape {
            inner: Arc::new(guarded(py, || Shape::disk(radius))?),
        })
    }

    /// A rod along x with spine `length`.
    #[staticmethod]
    fn rod(py: Python<'_>, length: f64, thickness: f64) -> PyResult<Self> {
        Ok(PyShape {
            inner: Arc::new(guarded(py, || Shape::rod(length, thickness))?),
        })
    }

    /// A (k, 2) polyline thickened to `thickness`.
    #[staticmethod]
    fn polyline(
        py: Python<'_>,
        vertices: PyReadonlyArray2<'_, f64>,
        thickness: f64,
        closed: bool,
    ) -> PyResult<Self> {
        let v = points(py, "vertices", &vertices)?;
        // watched: the exact union of a dense polyline costs the square of its vertices
        let s = watched(py, None, |mon| {
            Shape::polyline_watched(&v, thickness, closed, mon)
        })?;
        Ok(PyShape { inner: Arc::new(s) })
    }

    /// Estimated pairs of primitives the exact union of this polyline tests (its cost:
    /// ~1e7 a second), before building it.
    #[staticmethod]
    fn polyline_cost(
        py: Python<'_>,
        vertices: PyReadonlyArray2<'_, f64>,
        thickness: f64,
        closed: bool,
    ) -> PyResult<f64> {
        let v = points(py, "vertices", &vertices)?;
        guarded(py, || Ok(Shape::polyline_cost(&v, thickness, closed)))
    }

    /// Centre-line vertices, (k, 2).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v = self.inner.vertices();
        Array2::from_shape_fn((v.len(), 2), |(i, j)| v[i][j]).into_pyarray(py)
    }
    /// Full thickness.
    #[getter]
    fn thickness(&self) -> f64 {
        self.inner.thickness()
    }
    /// Whether the centre line is closed.
    #[getter]
    fn closed(&self) -> bool {
        self.inner.is_closed()
    }
    /// Whether every normal passes through the origin (a disk or a circular ring):
    /// frictionless contacts then hold only its two translations.
    #[getter]
    fn round(&self) -> bool {
        self.inner.is_round()
    }
    /// Exact union area of the thick shape.
    #[getter]
    fn area(&self) -> f64 {
        self.inner.area()
    }
    /// Centroid in the body frame.
    #[getter]
    fn centroid(&self) -> (f64, f64) {
        let c = self.inner.centroid();
        (c[0], c[1])
    }
    /// Polar moment about the centroid, unit density.
    #[getter]
    fn inertia(&self) -> f64 {
        self.inner.inertia()
    }
    /// Centre-line length.
    #[getter]
    fn arc_length(&self) -> f64 {
        self.inner.arc_length()
    }
    /// Largest distance from the origin to the thick shape.
    #[getter]
    fn bounding_radius(&self) -> f64 {
        self.inner.bounding_radius()
    }
    /// The constructor's parameters, as a dict with a "kind" key.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match self.inner.kind() {
            ShapeKind::Sesp {
                n,
                m,
                psi,
                aspect,
                tolerance,
            } => {
                d.set_item("kind", "sesp")?;
                d.set_item("n", n)?;
                d.set_item("m", m)?;
                d.set_item("psi", psi)?;
                d.set_item("aspect", aspect)?;
                d.set_item("tolerance", tolerance)?;
            }
            ShapeKind::Disk => d.set_item("kind", "disk")?,
            ShapeKind::Rod { length } => {
                d.set_item("kind", "rod")?;
                d.set_item("length", length)?;
            }
            ShapeKind::Polyline => d.set_item("kind", "polyline")?,
        }
        d.set_item("thickness", self.inner.thickness())?;
        Ok(d)
    }
    /// Boundary rings (outer CCW, holes CW), arcs at `max_step` radians per chord.
    fn outline<'py>(
        &self,
        py: Python<'py>,
        max_step: f64,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        let s = self.inner.clone();
        let rings = guarded(py, move || s.outline(max_step))?;
        Ok(rings
            .into_iter()
            .map(|r| Array2::from_shape_fn((r.len(), 2), |(i, j)| r[i][j]).into_pyarray(py))
            .collect())
    }
}

/// A core query over many pose pairs.
type ManyQuery<T> =
    fn(&Shape, &[Pose], &Shape, &[Pose], Option<&PeriodicBox>) -> Result<Vec<T>, SespError>;

/// Reads two (N, 3) pose arrays and the box, runs `query` without the GIL, returns an array.
fn pair_query<'py, T: numpy::Element + Send>(
    py: Python<'py>,
    a: &PyShape,
    poses_a: &PyReadonlyArray2<'py, f64>,
    b: &PyShape,
    poses_b: &PyReadonlyArray2<'py, f64>,
    r#box: Option<(f64, f64)>,
    query: ManyQuery<T>,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let pa = poses(py, "poses_a", poses_a)?;
    let pb = poses(py, "poses_b", poses_b)?;
    let bx = pbox(py, r#box)?;
    let (sa, sb) = (a.inner.clone(), b.inner.clone());
    let out = guarded(py, move || query(&sa, &pa, &sb, &pb, bx.as_ref()))?;
    Ok(Array1::from_vec(out).into_pyarray(py))
}

/// Overlap verdicts for matching rows of two (N, 3) pose arrays (or one row of `poses_a`
/// against all of `poses_b`); rayon, GIL released.
#[pyfunction]
#[pyo3(signature = (a, poses_a, b, poses_b, r#box=None))]
fn overlaps_many<'py>(
    py: Python<'py>,
    a: &PyShape,
    poses_a: PyReadonlyArray2<'py, f64>,
    b: &PyShape,
    poses_b: PyReadonlyArray2<'py, f64>,
    r#box: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    pair_query(py, a, &poses_a, b, &poses_b, r#box, geometry::overlaps_many)
}

/// Signed surface distances for matching rows of two (N, 3) pose arrays (or one row of
/// `poses_a` against all of `poses_b`).
#[pyfunction]
#[pyo3(signature = (a, poses_a, b, poses_b, r#box=None))]
fn distance_many<'py>(
    py: Python<'py>,
    a: &PyShape,
    poses_a: PyReadonlyArray2<'py, f64>,
    b: &PyShape,
    poses_b: PyReadonlyArray2<'py, f64>,
    r#box: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    pair_query(py, a, &poses_a, b, &poses_b, r#box, geometry::distance_many)
}

/// A query of two shapes at poses (x, y, angle), in a periodic box or none, run with
/// the GIL released.
fn placed_pair<T: Send>(
    py: Python<'_>,
    (a, pose_a): (&PyShape, (f64, f64, f64)),
    (b, pose_b): (&PyShape, (f64, f64, f64)),
    r#box: Option<(f64, f64)>,
    query: impl FnOnce(&Shape, &Pose, &Shape, &Pose, Option<&PeriodicBox>) -> Result<T, SespError>
        + Send,
) -> PyResult<T> {
    let bx = pbox(py, r#box)?;
    let pa = Pose::new(pose_a.0, pose_a.1, pose_a.2);
    let pb = Pose::new(pose_b.0, pose_b.1, pose_b.2);
    let (sa, sb) = (a.inner.clone(), b.inner.clone());
    guarded(py, move || query(&sa, &pa, &sb, &pb, bx.as_ref()))
}

/// Every contact between two placed shapes: (points (k,2), normals (k,2), depths (k,),
/// segment indices (k,2)).
#[pyfunction]
#[pyo3(signature = (a, pose_a, b, pose_b, r#box=None))]
#[allow(clippy::type_complexity)]
fn contacts<'py>(
    py: Python<'py>,
    a: &PyShape,
    pose_a: (f64, f64, f64),
    b: &PyShape,
    pose_b: (f64, f64, f64),
    r#box: Option<(f64, f64)>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<i64>>,
)> {
    let cs = placed_pair(py, (a, pose_a), (b, pose_b), r#box, geometry::contacts)?;
    let k = cs.len();
    let pts = Array2::from_shape_fn((k, 2), |(i, j)| cs[i].point[j]);
    let nrm = Array2::from_shape_fn((k, 2), |(i, j)| cs[i].normal[j]);
    let dep = Array1::from_iter(cs.iter().map(|c| c.depth));
    let seg = Array2::from_shape_fn((k, 2), |(i, j)| {
        if j == 0 {
            cs[i].segment_a as i64
        } else {
            cs[i].segment_b as i64
        }
    });
    Ok((
        pts.into_pyarray(py),
        nrm.into_pyarray(py),
        dep.into_pyarray(py),
        seg.into_pyarray(py),
    ))
}

/// The contact patches of two placed shapes under the elastic-foundation law (see
/// `sesp.contact_forces`): per patch its point, normal, depth, force on b and torques
/// (on a, on b) per unit stiffness, energy per unit stiffness, normal stiffness,
/// overlap length and bars.
#[pyfunction]
#[pyo3(signature = (a, pose_a, b, pose_b, r#box=None))]
fn patches<'py>(
    py: Python<'py>,
    a: &PyShape,
    pose_a: (f64, f64, f64),
    b: &PyShape,
    pose_b: (f64, f64, f64),
    r#box: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let ps = placed_pair(py, (a, pose_a), (b, pose_b), r#box, geometry::patches)?;
    let d = PyDict::new(py);
    let pair = |g: &dyn Fn(&geometry::Patch) -> [f64; 2]| {
        Array2::from_shape_fn((ps.len(), 2), |(k, j)| g(&ps[k])[j]).into_pyarray(py)
    };
    let one =
        |g: &dyn Fn(&geometry::Patch) -> f64| Array1::from_iter(ps.iter().map(g)).into_pyarray(py);
    d.set_item("point", pair(&|p| p.point))?;
    d.set_item("normal", pair(&|p| p.normal))?;
    d.set_item("force", pair(&|p| p.force))?;
    d.set_item("torque", pair(&|p| p.torque))?;
    d.set_item("depth", one(&|p| p.depth))?;
    d.set_item("energy", one(&|p| p.energy))?;
    d.set_item("stiffness", one(&|p| p.stiffness))?;
    d.set_item("length", one(&|p| p.length))?;
    d.set_item(
        "bars",
        Array1::from_iter(ps.iter().map(|p| p.bars)).into_pyarray(py),
    )?;
    Ok(d)
}

/// Runs `work` without the GIL, handing it a monitor that, between batches, re-takes the
/// GIL to honour Ctrl-C and to call `progress(done, total, value)`. A Python error from
/// either stops the work; it is returned beside the work's own result, so a method that
/// keeps what it finished (a dispersion) can hand that back with the error.
fn watched_keep<T: Send>(
    py: Python<'_>,
    progress: Option<Py<PyAny>>,
    work: impl FnOnce(&mut dyn sampling::streams::Monitor) -> Result<T, SespError> + Send,
) -> (PyResult<T>, Option<PyErr>) {
    let mut monitor = PyMonitor {
        progress,
        failure: None,
    };
    let result = guarded(py, || work(&mut monitor));
    (result, monitor.failure)
}

/// The engine's monitor from Python: Ctrl-C (checked at every report and every poll
/// inside a unit of work) and the `progress` callable (at reports only). The first
/// Python error stops the work and is kept.
struct PyMonitor {
    progress: Option<Py<PyAny>>,
    failure: Option<PyErr>,
}

impl PyMonitor {
    fn check(&mut self, report: Option<(u64, u64, f64)>) -> bool {
        Python::attach(|py| {
            let step = py
                .check_signals()
                .and_then(|_| match (&self.progress, report) {
                    (Some(cb), Some(args)) => cb.call1(py, args).map(|_| ()),
                    _ => Ok(()),
                });
            match step {
                Ok(()) => true,
                Err(e) => {
                    self.failure = Some(e);
                    false
                }
            }
        })
    }
}

impl sampling::streams::Monitor for PyMonitor {
    fn update(&mut self, done: u64, total: u64, value: f64) -> bool {
        self.check(Some((done, total, value)))
    }

    fn keep_going(&mut self) -> bool {
        self.check(None)
    }
}

/// [`watched_keep`] for methods that keep nothing when stopped: the Python error wins.
fn watched<T: Send>(
    py: Python<'_>,
    progress: Option<Py<PyAny>>,
    work: impl FnOnce(&mut dyn sampling::streams::Monitor) -> Result<T, SespError> + Send,
) -> PyResult<T> {
    match watched_keep(py, progress, work) {
        (_, Some(e)) => Err(e),
        (result, None) => result,
    }
}

/// Pairwise Monte Carlo of b around a (see `sesp.pairwise`); returns a dict of counts,
/// histograms and the kept samples as arrays.
#[pyfunction]
#[pyo3(signature = (a, b, samples, seed=0, half_width=None, keep="allowed", sampler="random", progress=None))]
#[allow(clippy::too_many_arguments)]
fn pairwise<'py>(
    py: Python<'py>,
    a: &PyShape,
    b: &PyShape,
    samples: u64,
    seed: u64,
    half_width: Option<f64>,
    keep: &str,
    sampler: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = PairwiseSpec {
        samples,
        seed,
        half_width,
        keep: keep.parse::<Keep>().map_err(|e| to_py(py, e))?,
        sampler: sampler.parse::<Sampler>().map_err(|e| to_py(py, e))?,
    };
    let (sa, sb) = (a.inner.clone(), b.inner.clone());
    let r = watched(py, progress, move |m| {
        sampling::pairwise(&sa, &sb, &spec, m)
    })?;
    let counts = |c: &[[u64; 2]]| Array2::from_shape_fn((c.len(), 2), |(i, j)| c[i][j]);
    let d = PyDict::new(py);
    d.set_item("samples", r.samples)?;
    d.set_item("overlaps", r.overlaps)?;
    d.set_item("half_width", r.half_width)?;
    d.set_item("reach", r.reach)?;
    d.set_item("square_area", r.square_area())?;
    d.set_item("excluded_area", r.excluded_area())?;
    d.set_item("excluded_area_stderr", r.excluded_area_stderr())?;
    d.set_item("chunk_size", sampling::pairwise::CHUNK)?;
    d.set_item("angle_counts", counts(&r.angle_counts).into_pyarray(py))?;
    d.set_item("radius_counts", counts(&r.radius_counts).into_pyarray(py))?;
    let st = r.chunk_stats;
    d.set_item("chunk_stats", (st.chunks, st.sum, st.sum_sq))?;
    d.set_item("x", Array1::from_vec(r.x).into_pyarray(py))?;
    d.set_item("y", Array1::from_vec(r.y).into_pyarray(py))?;
    d.set_item("dtheta", Array1::from_vec(r.dtheta).into_pyarray(py))?;
    d.set_item("overlap", Array1::from_vec(r.overlap).into_pyarray(py))?;
    Ok(d)
}

/// Random sequential addition (see `sesp.disperse`): a dict of poses (N, 3), species
/// (N,), attempts, reason, fraction, and `failure`: the Python exception (Ctrl-C or one
/// raised by `progress`) that stopped the run, or None; what was placed is kept either way.
#[pyfunction]
#[pyo3(signature = (shapes, r#box, target_fraction=None, max_failures=100_000, max_attempts=None, seed=0, counts=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn disperse<'py>(
    py: Python<'py>,
    shapes: Vec<PyRef<'py, PyShape>>,
    r#box: (f64, f64),
    target_fraction: Option<f64>,
    max_failures: u64,
    max_attempts: Option<u64>,
    seed: u64,
    counts: Option<Vec<u64>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let bx = PeriodicBox::new(r#box.0, r#box.1).map_err(|e| to_py(py, e))?;
    let owned: Vec<Arc<Shape>> = shapes.iter().map(|s| s.inner.clone()).collect();
    let spec = sampling::RsaSpec {
        target_fraction,
        max_failures,
        max_attempts,
        seed,
        counts,
    };
    let (result, failure) =
        watched_keep(py, progress, move |m| sampling::rsa(&owned, &bx, &spec, m));
    let r = result?;
    let poses = Array2::from_shape_fn((r.poses.len(), 3), |(i, j)| {
        let p = &r.poses[i];
        [p.x, p.y, p.angle][j]
    });
    let d = PyDict::new(py);
    d.set_item("poses", poses.into_pyarray(py))?;
    d.set_item("species", Array1::from_vec(r.species).into_pyarray(py))?;
    d.set_item("attempts", r.attempts)?;
    d.set_item("reason", r.reason.as_str())?;
    d.set_item("fraction", r.fraction)?;
    d.set_item("failure", failure.map(|e| e.into_value(py)))?;
    Ok(d)
}

/// Ordered-pair counts by origin distance over [0, r_max) (g(r)'s numerator).
#[pyfunction]
fn distance_histogram<'py>(
    py: Python<'py>,
    poses: PyReadonlyArray2<'py, f64>,
    r#box: (f64, f64),
    r_max: f64,
    bins: usize,
) -> PyResult<Bound<'py, PyArray1<u64>>> {
    let p = self::poses(py, "poses", &poses)?;
    let bx = PeriodicBox::new(r#box.0, r#box.1).map_err(|e| to_py(py, e))?;
    let h = guarded(py, move || {
        analysis::distance_histogram(&p, &bx, r_max, bins)
    })?;
    Ok(Array1::from_vec(h).into_pyarray(py))
}

/// SODA table of a configuration: dict of i, j, x, y, dtheta arrays.
#[pyfunction]
fn soda<'py>(
    py: Python<'py>,
    poses: PyReadonlyArray2<'py, f64>,
    r#box: (f64, f64),
    r_max: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let p = self::poses(py, "poses", &poses)?;
    let bx = PeriodicBox::new(r#box.0, r#box.1).map_err(|e| to_py(py, e))?;
    let s = guarded(py, move || analysis::soda(&p, &bx, r_max))?;
    let d = PyDict::new(py);
    d.set_item("i", Array1::from_vec(s.i).into_pyarray(py))?;
    d.set_item("j", Array1::from_vec(s.j).into_pyarray(py))?;
    d.set_item("x", Array1::from_vec(s.x).into_pyarray(py))?;
    d.set_item("y", Array1::from_vec(s.y).into_pyarray(py))?;
    d.set_item("dtheta", Array1::from_vec(s.dtheta).into_pyarray(py))?;
    Ok(d)
}

/// Per-pixel (count, Σcos Δθ, Σsin Δθ) of SODA points within `radius`, each (ny, nx).
#[pyfunction]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn soda_maps<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    dtheta: PyReadonlyArray1<'py, f64>,
    extent: [f64; 4],
    nx: usize,
    ny: usize,
    radius: f64,
) -> PyResult<(
    Bound<'py, PyArray2<u32>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
)> {
    let (x, y, t) = (
        x.as_array().to_vec(),
        y.as_array().to_vec(),
        dtheta.as_array().to_vec(),
    );
    let m = guarded(py, move || {
        analysis::soda_maps(&x, &y, &t, extent, nx, ny, radius)
    })?;
    let shape = (m.shape.1, m.shape.0);
    Ok((
        pixels(shape, m.count).into_pyarray(py),
        pixels(shape, m.cos).into_pyarray(py),
        pixels(shape, m.sin).into_pyarray(py),
    ))
}

/// A row-major (rows, columns) image from the core's flat pixel vector.
fn pixels<T>(shape: (usize, usize), v: Vec<T>) -> Array2<T> {
    Array2::from_shape_vec(shape, v).expect("the core returns rows × columns pixels")
}

/// Reads an (E, 2) integer array of body indices, each in [0, n) (checked by the core).
fn bar_list(py: Python<'_>, bars: &PyReadonlyArray2<'_, i64>, n: usize) -> PyResult<Vec<[u32; 2]>> {
    let shape = bars.shape();
    if shape[1] != 2 {
        return Err(param(
            py,
            "bars",
            format!("array of shape {shape:?}"),
            "an (E, 2) integer array of body indices",
        ));
    }
    let mut list = Vec::with_capacity(shape[0]);
    for (e, row) in bars.as_array().rows().into_iter().enumerate() {
        let ok = |v: i64| u32::try_from(v).ok();
        match (ok(row[0]), ok(row[1])) {
            (Some(a), Some(b)) => list.push([a, b]),
            _ => {
                return Err(param(
                    py,
                    "bars",
                    format!("row {e}: [{}, {}]", row[0], row[1]),
                    &format!("body indices in [0, {n})"),
                ))
            }
        }
    }
    Ok(list)
}

/// The (k, l) pebble game (see `sesp.rigidity.pebble_game`): dict of independent,
/// floppy_modes, bar_cluster, body_cluster, cluster_sizes.
#[pyfunction]
fn pebble_game<'py>(
    py: Python<'py>,
    n_bodies: usize,
    bars: PyReadonlyArray2<'py, i64>,
    k: u32,
    l: u32,
) -> PyResult<Bound<'py, PyDict>> {
    let list = bar_list(py, &bars, n_bodies)?;
    let r = guarded(py, move || {
        sesp_core::rigidity::pebble_game(n_bodies, &list, k, l)
    })?;
    let d = PyDict::new(py);
    game_items(py, &d, r)?;
    Ok(d)
}

/// The pebble game's arrays into `d` (shared by the game and the network analysis).
fn game_items<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    r: sesp_core::rigidity::PebbleGame,
) -> PyResult<()> {
    d.set_item(
        "independent",
        Array1::from_vec(r.independent).into_pyarray(py),
    )?;
    cluster_items(
        py,
        d,
        r.floppy_modes,
        r.bar_cluster,
        r.body_cluster,
        r.cluster_sizes,
    )
}

/// Zero modes and the cluster labels into `d` (the pebble game's and the matrix's).
fn cluster_items<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    floppy_modes: u64,
    bar_cluster: Vec<i64>,
    body_cluster: Vec<i64>,
    cluster_sizes: Vec<u64>,
) -> PyResult<()> {
    d.set_item("floppy_modes", floppy_modes)?;
    d.set_item(
        "bar_cluster",
        Array1::from_vec(bar_cluster).into_pyarray(py),
    )?;
    d.set_item(
        "body_cluster",
        Array1::from_vec(body_cluster).into_pyarray(py),
    )?;
    d.set_item(
        "cluster_sizes",
        Array1::from_vec(cluster_sizes).into_pyarray(py),
    )?;
    Ok(())
}

/// A network analysis's rattlers, bars and wrapping flags, in a new dict.
fn network_dict<'py>(
    py: Python<'py>,
    rattler: Vec<bool>,
    bars: &[[u32; 2]],
    wraps: &[[bool; 2]],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rattler", Array1::from_vec(rattler).into_pyarray(py))?;
    let b = Array2::from_shape_fn((bars.len(), 2), |(e, k)| bars[e][k] as i64);
    d.set_item("bars", b.into_pyarray(py))?;
    let w: Vec<(bool, bool)> = wraps.iter().map(|w| (w[0], w[1])).collect();
    d.set_item("wraps", w)?;
    Ok(d)
}

/// Rigid clusters of a contact network (see `sesp.rigidity.analyse`): rattlers, the
/// bars played, the game, and per cluster whether it wraps the box. `disk` says per
/// body whether it is a disk; `sliding` (one flag per contact) asks for friction;
/// `bars` (one per contact, 1 or 2) marks extended contacts.
#[pyfunction]
#[pyo3(signature = (disk, pairs, branch, r#box, sliding=None, bars=None))]
fn network_rigidity<'py>(
    py: Python<'py>,
    disk: Vec<bool>,
    pairs: PyReadonlyArray2<'py, i64>,
    branch: PyReadonlyArray2<'py, f64>,
    r#box: (f64, f64),
    sliding: Option<Vec<bool>>,
    bars: Option<Vec<u8>>,
) -> PyResult<Bound<'py, PyDict>> {
    let list = bar_list(py, &pairs, disk.len())?;
    let br = rows_per_contact(py, "branch", &branch, list.len())?;
    let bars = bars_per_contact(py, bars, list.len())?;
    let bx = PeriodicBox::new(r#box.0, r#box.1).map_err(|e| to_py(py, e))?;
    let contacts: Vec<ContactBar> = (0..list.len())
        .map(|e| ContactBar {
            second: (bars[e] > 1).then_some(([0.0; 2], [1.0, 0.0])),
            ..ContactBar::point_like(list[e][0], list[e][1], br[e])
        })
        .collect();
    let r = guarded(py, move || {
        sesp_core::rigidity::analyse_contacts(&disk, &contacts, sliding.as_deref(), &bx)
    })?;
    let d = network_dict(py, r.rattler, &r.bars, &r.wraps)?;
    game_items(py, &d, r.game)?;
    Ok(d)
}

/// `rows` as one (x, y) per contact, or a `ParameterError` naming `name`.
fn rows_per_contact(
    py: Python<'_>,
    name: &'static str,
    rows: &PyReadonlyArray2<'_, f64>,
    n: usize,
) -> PyResult<Vec<[f64; 2]>> {
    let v = points(py, name, rows)?;
    if v.len() != n {
        return Err(param(
            py,
            name,
            format!("{} rows", v.len()),
            &format!("one row per contact ({n})"),
        ));
    }
    Ok(v)
}

/// The bars of each contact (1 when not given), each 1 or 2.
fn bars_per_contact(py: Python<'_>, bars: Option<Vec<u8>>, n: usize) -> PyResult<Vec<u8>> {
    let bars = bars.unwrap_or_else(|| vec![1; n]);
    if bars.len() != n || bars.iter().any(|&b| !(1..=2).contains(&b)) {
        return Err(param(
            py,
            "bars",
            format!("{} entries", bars.len()),
            &format!("1 or 2 for each contact ({n})"),
        ));
    }
    Ok(bars)
}

/// `network_rigidity` by the rank of the rigidity matrix (see
/// `sesp.rigidity.analyse(method="matrix")`): the contacts' points and normals give
/// each bar's line (`second_point`, `second_normal`: the second bar of contacts with
/// `bars` 2), `centres` the bodies' reference points.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (disk, centres, pairs, branch, point, normal, r#box, tol, sliding=None, bars=None, second_point=None, second_normal=None))]
fn network_rigidity_matrix<'py>(
    py: Python<'py>,
    disk: Vec<bool>,
    centres: PyReadonlyArray2<'py, f64>,
    pairs: PyReadonlyArray2<'py, i64>,
    branch: PyReadonlyArray2<'py, f64>,
    point: PyReadonlyArray2<'py, f64>,
    normal: PyReadonlyArray2<'py, f64>,
    r#box: (f64, f64),
    tol: f64,
    sliding: Option<Vec<bool>>,
    bars: Option<Vec<u8>>,
    second_point: Option<PyReadonlyArray2<'py, f64>>,
    second_normal: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let list = bar_list(py, &pairs, disk.len())?;
    let n = list.len();
    let centres = points(py, "centres", &centres)?;
    let br = rows_per_contact(py, "branch", &branch, n)?;
    let pt = rows_per_contact(py, "point", &point, n)?;
    let nm = rows_per_contact(py, "normal", &normal, n)?;
    let bars = bars_per_contact(py, bars, n)?;
    let seconds = match (second_point, second_normal) {
        (Some(p), Some(q)) => Some((
            rows_per_contact(py, "second_point", &p, n)?,
            rows_per_contact(py, "second_normal", &q, n)?,
        )),
        (None, None) if bars.iter().all(|&b| b == 1) => None,
        _ => {
            return Err(param(
                py,
                "second_point",
                "missing",
                "second_point and second_normal for contacts of two bars",
            ))
        }
    };
    let contacts: Vec<ContactBar> = (0..n)
        .map(|e| ContactBar {
            i: list[e][0],
            j: list[e][1],
            branch: br[e],
            point: pt[e],
            normal: nm[e],
            second: match &seconds {
                Some((p, q)) if bars[e] > 1 => Some((p[e], q[e])),
                _ => None,
            },
        })
        .collect();
    let bx = PeriodicBox::new(r#box.0, r#box.1).map_err(|e| to_py(py, e))?;
    let r = guarded(py, move || {
        sesp_core::rigidity::analyse_matrix(
            &disk,
            &centres,
            &contacts,
            sliding.as_deref(),
            &bx,
            tol,
        )
    })?;
    let d = network_dict(py, r.rattler, &r.bars, &r.wraps)?;
    let m = r.matrix;
    d.set_item("rank", m.rank)?;
    cluster_items(
        py,
        &d,
        m.floppy_modes,
        m.bar_cluster,
        m.body_cluster,
        m.cluster_sizes,
    )?;
    d.set_item("gap", (m.gap[0], m.gap[1]))?;
    d.set_item("motion_gap", (m.motion_gap[0], m.motion_gap[1]))?;
    Ok(d)
}

fn frame_dict<'py>(
    py: Python<'py>,
    f: &sesp_core::dynamics::Frame,
    frictional: bool,
    stiffness: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let poses = Array2::from_shape_fn((f.poses.len(), 3), |(i, j)| {
        let p = &f.poses[i];
        [p.x, p.y, p.angle][j]
    });
    d.set_item("poses", poses.into_pyarray(py))?;
    d.set_item("box", (f.pbox.lx, f.pbox.ly))?;
    d.set_item("phi", f.phi)?;
    let c = &f.network;
    d.set_item(
        "i",
        Array1::from_iter(c.iter().map(|c| c.i)).into_pyarray(py),
    )?;
    d.set_item(
        "j",
        Array1::from_iter(c.iter().map(|c| c.j)).into_pyarray(py),
    )?;
    d.set_item(
        "depth",
        Array1::from_iter(c.iter().map(|c| c.patch.depth)).into_pyarray(py),
    )?;
    d.set_item(
        "length",
        Array1::from_iter(c.iter().map(|c| c.patch.length)).into_pyarray(py),
    )?;
    d.set_item(
        "bars",
        Array1::from_iter(c.iter().map(|c| c.patch.bars)).into_pyarray(py),
    )?;
    let pair = |g: &dyn Fn(&sesp_core::dynamics::PairContact) -> [f64; 2]| {
        Array2::from_shape_fn((c.len(), 2), |(k, j)| g(&c[k])[j])
    };
    d.set_item("point", pair(&|c| c.patch.point).into_pyarray(py))?;
    d.set_item("normal", pair(&|c| c.patch.normal).into_pyarray(py))?;
    d.set_item("branch", pair(&|c| c.branch).into_pyarray(py))?;
    let force = |c: &sesp_core::dynamics::PairContact| c.patch.force.map(|v| stiffness * v);
    d.set_item("force", pair(&force).into_pyarray(py))?;
    let torque = |c: &sesp_core::dynamics::PairContact| c.patch.torque.map(|v| stiffness * v);
    d.set_item("torque", pair(&torque).into_pyarray(py))?;
    d.set_item(
        "bar1_point",
        pair(&|c| c.patch.bar_points[0]).into_pyarray(py),
    )?;
    d.set_item(
        "bar1_normal",
        pair(&|c| c.patch.bar_normals[0]).into_pyarray(py),
    )?;
    d.set_item(
        "bar2_point",
        pair(&|c| c.patch.bar_points[1]).into_pyarray(py),
    )?;
    d.set_item(
        "bar2_normal",
        pair(&|c| c.patch.bar_normals[1]).into_pyarray(py),
    )?;
    // per contact, whether it slips at the Coulomb limit (None when frictionless)
    let sliding =
        frictional.then(|| Array1::from_iter(f.springs.iter().map(|s| s.sliding)).into_pyarray(py));
    d.set_item("sliding", sliding)?;
    // per contact, the tangential force on j along (−n_y, n_x)
    let tangential =
        frictional.then(|| Array1::from_iter(f.springs.iter().map(|s| s.force)).into_pyarray(py));
    d.set_item("tangential", tangential)?;
    Ok(d)
}

/// Quasi-static compression (see `sesp.pack`): dict of rows (column arrays), the
/// onset / rlp / rcp / last frames, `interrupted`, `steps_after_last_row`, and `failure` (the Python exception that
/// stopped the run, or None; what was finished is kept). `resume_from`: checkpoint bytes
/// to continue from instead of starting at `poses`; `checkpoint(bytes, rows, phi)` is called
/// after every accepted increment and at the end (an exception it raises stops the run).
#[pyfunction]
#[pyo3(signature = (shapes, species, poses, r#box, stiffness, tolerance, max_steps, max_move, rest_depth, relaxer, phi_step, precision, onset_pressure, rcp_overlap, phi_max, search_tolerance, dt_factor, stall_window, rigidity=true, frame_every=0.0, progress=None, resume_from=None, checkpoint=None, matrix_tol=None, friction=0.0, until="rcp", early_verdict=false))]
#[allow(clippy::too_many_arguments)]
fn pack<'py>(
    py: Python<'py>,
    shapes: Vec<PyRef<'py, PyShape>>,
    species: Vec<u32>,
    poses: PyReadonlyArray2<'py, f64>,
    r#box: (f64, f64),
    stiffness: f64,
    tolerance: f64,
    max_steps: u64,
    max_move: f64,
    rest_depth: f64,
    relaxer: &str,
    phi_step: f64,
    precision: f64,
    onset_pressure: f64,
    rcp_overlap: f64,
    phi_max: f64,
    search_tolerance: f64,
    dt_factor: f64,
    stall_window: u64,
    rigidity: bool,
    frame_every: f64,
    progress: Option<Py<PyAny>>,
    resume_from: Option<&[u8]>,
    checkpoint: Option<Py<PyAny>>,
    matrix_tol: Option<f64>,
    friction: f64,
    until: &str,
    early_verdict: bool,
) -> PyResult<Bound<'py, PyDict>> {
    use sesp_core::dynamics::{PackSpec, RelaxSpec, Until};
    let until = match until {
        "onset" => Until::Onset,
        "rlp" => Until::Rlp,
        "rcp" => Until::Rcp,
        other => {
            return Err(param(
                py,
                "until",
                format!("{other:?}"),
                "one of \"onset\", \"rlp\", \"rcp\"",
            ))
        }
    };
    let relaxer = relaxer_named(py, relaxer, friction)?;
    let p = self::poses(py, "poses", &poses)?;
    let bx = PeriodicBox::new(r#box.0, r#box.1).map_err(|e| to_py(py, e))?;
    let owned: Vec<Shape> = shapes.iter().map(|s| (*s.inner).clone()).collect();
    let spec = PackSpec {
        relax: RelaxSpec {
            stiffness,
            tolerance,
            max_steps,
            max_move,
            rest_depth,
            rest_pressure: 0.0,
            dt_factor,
            stall_window,
            relaxer,
            friction,
        },
        phi_step,
        precision,
        onset_pressure,
        rcp_overlap,
        phi_max,
        search_tolerance,
        rigidity,
        matrix_tol,
        frame_every,
        until,
        early_verdict,
    };
    let partial = match resume_from {
        Some(b) => Some(sesp_core::dynamics::Packing::from_bytes(b).map_err(|e| to_py(py, e))?),
        None => None,
    };
    let mut write_failure: Option<PyErr> = None;
    let failed = &mut write_failure;
    let (result, failure) = watched_keep(py, progress, move |m| {
        use sesp_core::dynamics::{resume, start};
        let first = match partial {
            Some(done) => done,
            None => start(&owned, &species, p, bx, &spec)?,
        };
        let mut hook = |state: &sesp_core::dynamics::Packing| match &checkpoint {
            None => true,
            Some(cb) => Python::attach(|py| {
                let bytes = PyBytes::new(py, &state.to_bytes());
                match cb.call1(py, (bytes, state.rows.len(), state.last.phi)) {
                    Ok(_) => true,
                    Err(e) => {
                        *failed = Some(e);
                        false
                    }
                }
            }),
        };
        resume(&owned, &species, first, &spec, m, &mut hook)
    });
    let failure = failure.or(write_failure);
    let r = result?;
    let d = PyDict::new(py);
    let rows = PyDict::new(py);
    let col = |f: &dyn Fn(&sesp_core::dynamics::Row) -> f64| {
        Array1::from_iter(r.rows.iter().map(f)).into_pyarray(py)
    };
    rows.set_item("phi", col(&|r| r.phi))?;
    rows.set_item("number_density", col(&|r| r.density))?;
    rows.set_item("z", col(&|r| r.z))?;
    rows.set_item("z_nonrattler", col(&|r| r.z_nonrattler))?;
    rows.set_item("rattler_fraction", col(&|r| r.rattlers))?;
    rows.set_item("pressure", col(&|r| r.pressure))?;
    rows.set_item("energy", col(&|r| r.energy))?;
    rows.set_item("max_overlap", col(&|r| r.max_overlap))?;
    rows.set_item("steps", col(&|r| r.steps as f64))?;
    rows.set_item("rejected_steps", col(&|r| r.rejected_steps as f64))?;
    rows.set_item("seconds", col(&|r| r.seconds))?;
    rows.set_item("converged", col(&|r| r.converged as u8 as f64))?;
    rows.set_item("jammed", col(&|r| r.jammed as u8 as f64))?;
    rows.set_item("stalled", col(&|r| r.stalled as u8 as f64))?;
    rows.set_item("rigid_fraction", col(&|r| r.rigid_fraction))?;
    rows.set_item("spans", col(&|r| r.spans as u8 as f64))?;
    rows.set_item("floppy_modes", col(&|r| r.floppy_modes as f64))?;
    // NaN: not computed (no contact can slip without friction)
    let frictional = friction > 0.0;
    let slip = |r: &sesp_core::dynamics::Row| if frictional { r.sliding } else { f64::NAN };
    rows.set_item("sliding_fraction", col(&slip))?;
    d.set_item("rows", rows)?;
    d.set_item(
        "onset",
        r.onset
            .as_ref()
            .map(|f| frame_dict(py, f, frictional, stiffness))
            .transpose()?,
    )?;
    d.set_item(
        "rlp",
        r.rlp
            .as_ref()
            .map(|f| frame_dict(py, f, frictional, stiffness))
            .transpose()?,
    )?;
    d.set_item(
        "rcp",
        r.rcp
            .as_ref()
            .map(|f| frame_dict(py, f, frictional, stiffness))
            .transpose()?,
    )?;
    d.set_item("last", frame_dict(py, &r.last, frictional, stiffness)?)?;
    let kept: Vec<Bound<'py, PyDict>> = r
        .frames
        .iter()
        .map(|f| frame_dict(py, f, frictional, stiffness))
        .collect::<PyResult<_>>()?;
    d.set_item("frames", kept)?;
    d.set_item("interrupted", r.interrupted)?;
    d.set_item("box_limited", r.box_limited)?;
    d.set_item("steps_after_last_row", r.rejected_steps)?;
    d.set_item("failure", failure.map(|e| e.into_value(py)))?;
    Ok(d)
}

/// Per cluster label, (wraps along x, wraps along y) of its bars in a periodic box.
#[pyfunction]
fn wrapping(
    py: Python<'_>,
    n_bodies: usize,
    bars: PyReadonlyArray2<'_, i64>,
    branch: PyReadonlyArray2<'_, f64>,
    labels: PyReadonlyArray1<'_, i64>,
    r#box: (f64, f64),
) -> PyResult<Vec<(bool, bool)>> {
    let b = bar_list(py, &bars, n_bodies)?;
    let br = points(py, "branch", &branch)?;
    let lab = labels.as_array().to_vec();
    let bx = PeriodicBox::new(r#box.0, r#box.1).map_err(|e| to_py(py, e))?;
    let w = guarded(py, move || {
        sesp_core::rigidity::wrapping(n_bodies, &b, &br, &lab, &bx)
    })?;
    Ok(w.into_iter().map(|[x, y]| (x, y)).collect())
}

/// Bytes this process can still allocate as far as the system says (None: unknown):
/// what the core checks its estimates against (`sesp_core::memory`).
#[pyfunction]
fn available_memory() -> Option<u64> {
    sesp_core::memory::available()
}

/// Every relaxer name a run accepts, `"auto"` first, from the core's one list.
fn relaxer_names() -> Vec<&'static str> {
    std::iter::once(Relaxer::AUTO)
        .chain(Relaxer::NAMES.iter().map(|&(name, _)| name))
        .collect()
}

/// The relaxer called `name` (`"auto"` resolved for `friction`), or the error that
/// lists the names.
fn relaxer_named(py: Python<'_>, name: &str, friction: f64) -> PyResult<Relaxer> {
    Relaxer::named(name, friction).ok_or_else(|| {
        let choices: Vec<String> = relaxer_names().iter().map(|n| format!("{n:?}")).collect();
        param(
            py,
            "relaxer",
            format!("{name:?}"),
            &format!("one of {}", choices.join(", ")),
        )
    })
}

/// The relaxer a run with `relaxer` and `friction` uses (`"auto"` resolved), by name.
#[pyfunction]
fn relaxer_for(py: Python<'_>, relaxer: &str, friction: f64) -> PyResult<&'static str> {
    relaxer_named(py, relaxer, friction).map(Relaxer::name)
}

/// Number of threads in the global rayon pool.
#[pyfunction]
fn num_threads() -> usize {
    rayon::current_num_threads()
}

#[pymodule]
fn _sesp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyShape>()?;
    m.add_function(wrap_pyfunction!(overlaps_many, m)?)?;
    m.add_function(wrap_pyfunction!(distance_many, m)?)?;
    m.add_function(wrap_pyfunction!(contacts, m)?)?;
    m.add_function(wrap_pyfunction!(pairwise, m)?)?;
    m.add_function(wrap_pyfunction!(disperse, m)?)?;
    m.add_function(wrap_pyfunction!(distance_histogram, m)?)?;
    m.add_function(wrap_pyfunction!(soda, m)?)?;
    m.add_function(wrap_pyfunction!(soda_maps, m)?)?;
    m.add_function(wrap_pyfunction!(pebble_game, m)?)?;
    m.add_function(wrap_pyfunction!(network_rigidity_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(pack, m)?)?;
    m.add_function(wrap_pyfunction!(wrapping, m)?)?;
    m.add_function(wrap_pyfunction!(network_rigidity, m)?)?;
    m.add_function(wrap_pyfunction!(patches, m)?)?;
    m.add_function(wrap_pyfunction!(num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(relaxer_for, m)?)?;
    m.add_function(wrap_pyfunction!(available_memory, m)?)?;
    m.add("RELAXERS", PyTuple::new(m.py(), relaxer_names())?)?;
    m.add("MEMORY_SHARE", sesp_core::memory::SHARE)?;
    m.add("DEFAULT_TOLERANCE", geometry::DEFAULT_TOLERANCE)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
