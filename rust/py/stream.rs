//! Wrapper of `decoder::Stream`: the decoder fed frame by frame. The public
//! `primimit.Stream` holds it and carries the docs.

use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::prelude::*;

use super::decoder::{to_i64, Matrix, PyDecoderModel, Table, Vector};
use super::detached;
use crate::decoder::{Levels, Stream, StreamConfig, StreamOutput};

/// What became final: the segments' columns (as `decode`'s table), per segment its laid
/// positions and phases, the frame each was decided at, and the idle runs.
type Output<'py> = (
    Table<'py>,
    Vec<Matrix<'py>>,
    Vec<Vector<'py, i64>>,
    Vector<'py, i64>,
    Vec<(usize, usize)>,
);

fn to_python(py: Python<'_>, out: StreamOutput, d: usize) -> PyResult<Output<'_>> {
    let seg = &out.segments;
    let ints = |f: &dyn Fn(usize) -> usize| {
        (0..seg.len())
            .map(|k| to_i64(f(k)))
            .collect::<Vec<_>>()
            .into_pyarray(py)
    };
    let floats =
        |f: &dyn Fn(usize) -> f64| (0..seg.len()).map(f).collect::<Vec<_>>().into_pyarray(py);
    let table = (
        ints(&|k| seg[k].description),
        ints(&|k| seg[k].first),
        ints(&|k| seg[k].last),
        floats(&|k| seg[k].cost),
        floats(&|k| seg[k].confidence),
        floats(&|k| seg[k].turns),
    );
    let mut positions = Vec::with_capacity(seg.len());
    let mut phases = Vec::with_capacity(seg.len());
    for s in seg {
        let rows = s.positions.len() / d.max(1);
        let array = ndarray::Array2::from_shape_vec((rows, d), s.positions.clone())
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        positions.push(array.into_pyarray(py));
        let p: Vec<i64> = s.phases.iter().map(|&p| to_i64(p)).collect();
        phases.push(p.into_pyarray(py));
    }
    let decided: Vec<i64> = out.decided.iter().map(|&f| to_i64(f)).collect();
    Ok((table, positions, phases, decided.into_pyarray(py), out.idle))
}

/// `DecoderStream(model, max_lag_s, warmup_s, beam, fps, floor=None, extent=None)`.
#[pyclass(name = "DecoderStream", module = "primimit._core")]
struct PyDecoderStream {
    stream: Stream,
    d: usize,
}

#[pymethods]
impl PyDecoderStream {
    #[new]
    #[pyo3(signature = (model, max_lag_s, warmup_s, beam, fps, floor=None, extent=None))]
    #[allow(clippy::too_many_arguments)] // the config's fields and the stream's levels
    fn new(
        model: &PyDecoderModel,
        max_lag_s: f64,
        warmup_s: f64,
        beam: f64,
        fps: f64,
        floor: Option<f64>,
        extent: Option<f64>,
    ) -> PyResult<Self> {
        let config =
            StreamConfig::new(max_lag_s, warmup_s, beam).map_err(super::errors::to_pyerr)?;
        let d = model.model.n_dims;
        let levels = Levels { floor, extent };
        let stream = Stream::new(model.model.clone(), config, fps, levels)
            .map_err(super::errors::to_pyerr)?;
        Ok(Self { stream, d })
    }

    /// `push(frames (n, d)) -> output`: the frames are copied before the GIL is released.
    fn push<'py>(
        &mut self,
        py: Python<'py>,
        frames: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Output<'py>> {
        let owned = frames.as_array().to_owned();
        let stream = &mut self.stream;
        let out = detached(py, move || stream.push(owned.view()))?;
        to_python(py, out, self.d)
    }

    /// `flush() -> output`: ends the current run.
    fn flush<'py>(&mut self, py: Python<'py>) -> PyResult<Output<'py>> {
        let stream = &mut self.stream;
        let out = detached(py, move || stream.flush())?;
        to_python(py, out, self.d)
    }

    /// `partial() -> [(description, first, last, cost)]`: the open best guess.
    fn partial(&self) -> Vec<(usize, usize, usize, f64)> {
        self.stream.partial()
    }

    /// Frames received.
    fn received(&self) -> usize {
        self.stream.received()
    }

    /// `(floor, extent)` in use, once known.
    fn levels(&self) -> Option<(f64, f64)> {
        self.stream.levels()
    }
}

/// The stream config's defaults: `(max_lag_s, warmup_s, beam)`.
#[pyfunction]
fn stream_defaults() -> (f64, f64, f64) {
    let c = StreamConfig::default();
    (c.max_lag_s(), c.warmup_s(), c.beam())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDecoderStream>()?;
    m.add_function(wrap_pyfunction!(stream_defaults, m)?)?;
    Ok(())
}
