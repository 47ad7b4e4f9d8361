//! SPEC §2–§4 on spot.obj against the independent implementation's golden values
//! (../shared/golden, README.md there).

mod common;
use common::*;
use sidm_saliency::*;

fn spot() -> Option<TestMesh> {
    load_obj(&shared_mesh("spot.obj"))
}

#[test]
fn golden_spot_curvature_both_estimators() {
    let Some(m) = spot() else { return };
    for kind in [CurvatureKind::Taubin, CurvatureKind::Cotan] {
        let want = read_values(&golden(&format!("spot.{}.curvature.txt", kind.name())));
        let got = mean_curvature(&m.positions, &m.faces, kind);
        let err = rel_max_err(&got, &want);
        eprintln!("{}: curvature max rel err {err:e}", kind.name());
        assert!(err < 1e-12, "{}: curvature err {err:e}", kind.name());
    }
}

#[test]
fn golden_spot_saliency_both_estimators() {
    let Some(m) = spot() else { return };
    for kind in [CurvatureKind::Taubin, CurvatureKind::Cotan] {
        let want = read_values(&golden(&format!("spot.{}.saliency.txt", kind.name())));
        let opts = SaliencyOptions { curvature: kind, ..Default::default() };
        let got = saliency(&m.positions, &m.faces, &opts).unwrap();
        let err = rel_max_err(&got.values, &want);
        eprintln!("{}: saliency max rel err {err:e}", kind.name());
        assert!(err < 1e-12, "{}: saliency err {err:e}", kind.name());
    }
}

#[test]
fn golden_spot_compare_both_estimators() {
    let Some(src) = spot() else { return };
    let Some(half) = load_obj(&golden("spot-half.obj")) else { return };
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(golden("spot-compare.json")).unwrap()).unwrap();
    for kind in [CurvatureKind::Taubin, CurvatureKind::Cotan] {
        let want = &json["compare"][kind.name()];
        let opts = CompareOptions { curvature: kind, ..Default::default() };
        let c = compare((&src.positions, &src.faces), (&half.positions, &half.faces), &opts).unwrap();
        eprintln!("{}: {c:?}", kind.name());
        assert_eq!(c.bins as u64, want["bins"].as_u64().unwrap());
        let close = |a: f64, key: &str| {
            let b = want[key].as_f64().unwrap();
            assert!(((a - b) / b).abs() < 1e-12, "{} {key}: {a} vs {b}", kind.name());
        };
        close(c.diagonal, "diagonal");
        close(c.h_source, "h_source");
        close(c.h_other, "h_other");
        close(c.sidm, "sidm");
    }
}
