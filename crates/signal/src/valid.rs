//! The checked-parameters newtype every algorithm crate uses.

/// Declares `Valid(Params)`, the checked form of a parameter struct: made only by
/// `Params::check` (the field is private to the module that declares it), so holding one
/// proves every parameter is in range; it derefs to the parameters.
///
/// ```
/// fewimu_signal::valid_params!(#[derive(Debug, Clone, Copy)] ValidWindow(Window));
/// #[derive(Debug, Clone, Copy)]
/// pub struct Window { pub seconds: f64 }
/// impl Window {
///     pub fn check(&self) -> Result<ValidWindow, String> {
///         if self.seconds > 0.0 { Ok(ValidWindow(*self)) } else { Err("seconds ≤ 0".into()) }
///     }
/// }
/// assert_eq!(Window { seconds: 2.0 }.check().unwrap().seconds, 2.0);
/// assert!(Window { seconds: 0.0 }.check().is_err());
/// ```
#[macro_export]
macro_rules! valid_params {
    ($(#[$attr:meta])* $valid:ident($params:ident)) => {
        #[doc = concat!("Checked [`", stringify!($params), "`]: made only by [`", stringify!($params),
            "::check`], so holding one proves every parameter is in range.")]
        $(#[$attr])*
        pub struct $valid($params);

        impl $valid {
            /// The parameters.
            pub fn params(&self) -> &$params {
                &self.0
            }
        }

        impl ::std::ops::Deref for $valid {
            type Target = $params;

            fn deref(&self) -> &$params {
                &self.0
            }
        }
    };
}
