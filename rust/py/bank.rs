//! `PrimitiveBank`: a primitive set's descriptions converted once into owned, validated
//! Rust data, which the response kernels, the decoder model and matching read in place.
//! Frozen, so a kernel may read it with the GIL released: no Python thread can change it.

use ndarray::{Array2, ArrayView2};
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;

use super::errors::to_pyerr;
use crate::response::PrimitiveBank;

/// `PrimitiveBank(descriptions)`: N `(l_i, d)` gradient arrays, copied and checked (at least
/// one, none empty, one `d` of 2 or 3, finite); `with_scales(scales)` gives the same bank
/// with a response factor per description.
#[pyclass(name = "PrimitiveBank", module = "primimit._core", frozen)]
pub(crate) struct PyPrimitiveBank {
    /// The descriptions as given (the decoder model and matching read them).
    descriptions: Vec<Array2<f64>>,
    /// The response kernels' form of the same descriptions.
    pub(crate) bank: PrimitiveBank,
}

impl PyPrimitiveBank {
    /// Views of the descriptions, in order.
    pub(crate) fn views(&self) -> Vec<ArrayView2<'_, f64>> {
        self.descriptions.iter().map(|a| a.view()).collect()
    }
}

#[pymethods]
impl PyPrimitiveBank {
    /// Copies with `to_owned_array`, which takes no numpy borrow (cheaper than N borrows),
    /// under the GIL.
    #[new]
    fn new(descriptions: Vec<Bound<'_, PyArray2<f64>>>) -> PyResult<Self> {
        let descriptions: Vec<_> = descriptions
            .iter()
            .map(PyArrayMethods::to_owned_array)
            .collect();
        let views: Vec<_> = descriptions.iter().map(|a| a.view()).collect();
        let bank = PrimitiveBank::new(&views).map_err(to_pyerr)?;
        Ok(Self { descriptions, bank })
    }

    /// The same descriptions with `R_i -> scales[i] * R_i` (one finite factor > 0 each).
    fn with_scales(&self, scales: PyReadonlyArray1<'_, f64>) -> PyResult<Self> {
        let bank = self
            .bank
            .clone()
            .with_scales(&scales.as_array().to_vec())
            .map_err(to_pyerr)?;
        Ok(Self {
            descriptions: self.descriptions.clone(),
            bank,
        })
    }

    fn __len__(&self) -> usize {
        self.bank.len()
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPrimitiveBank>()
}
