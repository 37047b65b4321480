//! How encoder and build errors are answered over HTTP: oversized photos are
//! `413`, files that are not images `415`, everything else about the photos
//! or the face `422`. A refused photo pair (`EncodeError::Refused`, and
//! `EncodeError::NoFace`) is a `422` whose `detail` is the refusal's text and
//! whose extension members `refusal` (the kind, e.g. `no_face`) and `view`
//! (`front`, `profile` or null for the pair) let a client show it on the
//! photo it is about. Which errors happen is the encoder's and
//! personalisation's business; this only writes them.

use super::problem::Problem;
use crate::encoder::{EncodeError, Refusal, View};
use crate::personalize::build::BuildError;
use axum::http::StatusCode;
use serde_json::Value;

/// The kind of a refusal as its JSON names it (`no_face`, `several_faces`, …).
fn refusal_kind(r: &Refusal) -> Value {
    serde_json::to_value(r)
        .ok()
        .and_then(|v| v.get("kind").cloned())
        .unwrap_or(Value::Null)
}

fn view_value(view: Option<View>) -> Value {
    view.map_or(Value::Null, |v| Value::String(v.to_string()))
}

/// A `422` refusal problem.
fn refused(detail: String, kind: Value, view: Option<View>) -> Problem {
    Problem::new(StatusCode::UNPROCESSABLE_ENTITY, "refused", detail)
        .with("refusal", kind)
        .with("view", view_value(view))
}

impl From<&EncodeError> for Problem {
    fn from(e: &EncodeError) -> Problem {
        use EncodeError as E;
        match e {
            E::Refused(r) => refused(r.to_string(), refusal_kind(r), r.view()),
            E::NoFace { view, .. } => refused(e.to_string(), "no_face".into(), Some(*view)),
            E::TooBig { .. } | E::TooBigToDecode { .. } => Problem::too_large(e.to_string()),
            E::NotAnImage { .. } => Problem::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "not-an-image",
                e.to_string(),
            ),
            _ => Problem::unprocessable(e.to_string()),
        }
    }
}

impl From<&BuildError> for Problem {
    fn from(e: &BuildError) -> Problem {
        match e {
            BuildError::Encode(e) => e.into(),
            other => Problem::unprocessable(format!("building the model: {other}")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_is_422_with_its_text_kind_and_view() {
        let r = Refusal::NoFace {
            view: View::Profile,
        };
        let p = Problem::from(&EncodeError::Refused(r.clone()));
        assert_eq!(p.status, 422);
        assert_eq!(p.detail, r.to_string());
        assert_eq!(p.detail, "no face found in the profile photo");
        assert_eq!(p.extensions["refusal"], "no_face");
        assert_eq!(p.extensions["view"], "profile");
        let json = serde_json::to_value(&p).unwrap();
        assert_eq!(json["refusal"], "no_face");
        assert_eq!(json["view"], "profile");
        assert_eq!(json["detail"], "no face found in the profile photo");
    }

    #[test]
    fn a_pair_refusal_names_no_view() {
        let r = Refusal::NotOnePerson {
            detail: "heights disagree by 30 %".into(),
        };
        let p = Problem::from(&BuildError::Encode(EncodeError::Refused(r.clone())));
        assert_eq!(p.status, 422);
        assert_eq!(p.detail, r.to_string());
        assert_eq!(p.extensions["refusal"], "not_one_person");
        assert_eq!(p.extensions["view"], Value::Null);
        let frontal = Problem::from(&EncodeError::Refused(Refusal::ProfileIsFrontal {
            degrees: 10.0,
        }));
        assert_eq!(frontal.extensions["view"], "profile");
    }

    #[test]
    fn no_head_found_is_a_no_face_refusal_of_that_photo() {
        let e = EncodeError::NoFace {
            view: View::Front,
            reason: "nothing stands out from the background".into(),
        };
        let p = Problem::from(&e);
        assert_eq!(p.status, 422);
        assert_eq!(p.detail, e.to_string());
        assert!(p.detail.contains("no head found"), "{}", p.detail);
        assert_eq!(p.extensions["refusal"], "no_face");
        assert_eq!(p.extensions["view"], "front");
    }

    #[test]
    fn photo_errors_keep_their_statuses_and_carry_no_refusal() {
        let big = EncodeError::TooBig {
            view: View::Front,
            width: 9000,
            height: 9000,
            max_pixels: 1000,
        };
        let cases = [
            (big, 413),
            (EncodeError::NotAnImage { view: View::Front }, 415),
            (
                EncodeError::Truncated {
                    view: View::Profile,
                },
                422,
            ),
        ];
        for (e, status) in cases {
            let p = Problem::from(&e);
            assert_eq!(
                (p.status, p.detail.as_str()),
                (status, e.to_string().as_str())
            );
            assert!(p.extensions.get("refusal").is_none(), "{e}");
        }
    }
}
