//! `modelDescription.xml` as typed structures: the shared reader of the
//! `dualv-fmi2-description` crate, re-exported so the harness' users keep their paths.
//! Its errors are held, as they are, by [`crate::Error::Description`].
pub use dualv_fmi2_description::*;

impl From<dualv_fmi2_description::Error> for crate::Error {
    fn from(error: dualv_fmi2_description::Error) -> Self {
        crate::Error::Description(error)
    }
}
