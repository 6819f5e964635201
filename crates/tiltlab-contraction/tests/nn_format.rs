//! JSON save/load of trained networks: exact round trips and refusal of bad files.

use nalgebra::Vector3;
use tiltlab_contraction::lorenz::psi_sin;
use tiltlab_contraction::metric::{ContractionMetric, FeedbackPotential};
use tiltlab_contraction::nn::{
    Condition, Constants, FormatError, MetricNetwork, NeuralMetric, NeuralPotential,
    Parametrisation, PotentialInput, PotentialNetwork,
};
use tiltlab_sim::rng::{Purpose, Stream};

fn metric_network(param: Parametrisation, reference: usize) -> MetricNetwork {
    let mut rng = Stream::new(21, 0, Purpose::Other(910));
    let constants = Constants::from_raw([29.5, -0.3, 0.123_456_789_012_345_6, 1e-17]).expect("c");
    let mut net = MetricNetwork::new(
        3,
        reference,
        &[7, 5],
        param,
        Condition::QIdentity,
        constants,
        &mut rng,
    )
    .expect("network");
    let mut offset = vec![0.1, -0.2, 20.0];
    let mut scale = vec![10.0, 3.0, 1.0 / 3.0];
    offset.extend(std::iter::repeat_n(0.0, reference));
    scale.extend(std::iter::repeat_n(1.0, reference));
    net.mlp_mut()
        .set_input_normalisation(offset, scale)
        .expect("normalisation");
    net
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn nn_metric_round_trip_is_exact() {
    for (param, reference) in [
        (Parametrisation::Factor { floor: 1e-3 }, 0),
        (Parametrisation::Direct, 1),
    ] {
        let net = metric_network(param, reference);
        let json = net.to_json().expect("save");
        let back = MetricNetwork::from_json(&json).expect("load");
        assert_eq!(back, net, "round trip must reproduce the network");
        assert_eq!(bits(back.mlp().params()), bits(net.mlp().params()));
        assert_eq!(bits(&back.constants().raw()), bits(&net.constants().raw()));
        assert_eq!(
            bits(back.mlp().input_scale()),
            bits(net.mlp().input_scale())
        );
        // A second round trip gives the identical text.
        assert_eq!(back.to_json().expect("save"), json);
        let x = Vector3::new(1.0, -3.0, 25.0);
        let (a, b) = if reference == 1 {
            (
                NeuralMetric::<3, 1>::with_reference(net.clone(), psi_sin).expect("m"),
                NeuralMetric::<3, 1>::with_reference(back.clone(), psi_sin).expect("m"),
            )
        } else {
            (
                NeuralMetric::<3, 1>::new(net.clone()).expect("m"),
                NeuralMetric::<3, 1>::new(back.clone()).expect("m"),
            )
        };
        assert_eq!(a.metric(&x, 0.3), b.metric(&x, 0.3));
        assert_eq!(a.partials(&x, 0.3), b.partials(&x, 0.3));
    }
}

#[test]
fn nn_metric_file_is_documented_json() {
    let net = metric_network(Parametrisation::Factor { floor: 1e-3 }, 0);
    let json = net.to_json().expect("save");
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    assert_eq!(v["format"], "tiltlab-nn-metric");
    assert_eq!(v["version"], 1);
    assert_eq!(v["states"], 3);
    assert_eq!(v["output_order"], "upper_row_major");
    assert_eq!(
        v["network"]["output_scale"],
        serde_json::json!([1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    );
    assert_eq!(v["parametrisation"]["kind"], "factor");
    assert_eq!(v["condition"], "q_identity");
    let layers = v["network"]["layers"].as_array().expect("layers");
    assert_eq!(layers.len(), 3);
    assert_eq!(layers[0]["inputs"], 3);
    assert_eq!(layers[0]["outputs"], 7);
    assert_eq!(layers[0]["activation"], "tanh");
    assert_eq!(layers[2]["activation"], "linear");
    assert_eq!(layers[2]["outputs"], 6);
    // weight rows are outputs (PyTorch layout): W[o][i] = W(o, i).
    let w01 = layers[0]["weight"][0][1].as_f64().expect("entry");
    assert_eq!(w01, net.mlp().weight(0)[(0, 1)]);
    assert!((v["constants"]["rho"].as_f64().expect("rho") - 29.501).abs() < 1e-12);
}

#[test]
fn nn_bad_files_are_refused() {
    let net = metric_network(Parametrisation::Direct, 0);
    let json = net.to_json().expect("save");
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["version"] = serde_json::json!(2);
    assert!(matches!(
        MetricNetwork::from_json(&v.to_string()),
        Err(FormatError::Version {
            found: 2,
            supported: 1
        })
    ));
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["format"] = serde_json::json!("tiltlab-nn-potential");
    assert!(matches!(
        MetricNetwork::from_json(&v.to_string()),
        Err(FormatError::Format { .. })
    ));
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["constants"]["rho"] = serde_json::json!(1.0);
    assert!(matches!(
        MetricNetwork::from_json(&v.to_string()),
        Err(FormatError::Inconsistent(_))
    ));
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["states"] = serde_json::json!(2);
    assert!(matches!(
        MetricNetwork::from_json(&v.to_string()),
        Err(FormatError::Invalid(_))
    ));
    let mut v: serde_json::Value = serde_json::from_str(&json).expect("json");
    v["network"]["layers"][1]["weight"][0] = serde_json::json!([1.0]);
    assert!(matches!(
        MetricNetwork::from_json(&v.to_string()),
        Err(FormatError::Inconsistent(_))
    ));
    assert!(matches!(
        MetricNetwork::from_json("{"),
        Err(FormatError::Json(_))
    ));
    let mut nan = net.clone();
    nan.mlp_mut().params_mut()[0] = f64::NAN;
    assert!(matches!(nan.to_json(), Err(FormatError::Invalid(_))));
}

#[test]
fn nn_potential_round_trip_is_exact() {
    let mut rng = Stream::new(22, 0, Purpose::Other(911));
    let mut net =
        PotentialNetwork::new(PotentialInput::State, 3, 1, 1, &[6, 4], &mut rng).expect("net");
    net.mlp_mut().set_output_scale(vec![3.7]).expect("scale");
    let json = net.to_json().expect("save");
    let back = PotentialNetwork::from_json(&json).expect("load");
    assert_eq!(back, net);
    assert_eq!(bits(back.mlp().params()), bits(net.mlp().params()));
    let a = NeuralPotential::<3, 1>::with_reference(net, psi_sin).expect("p");
    let b = NeuralPotential::<3, 1>::with_reference(back, psi_sin).expect("p");
    let x = Vector3::new(0.5, 0.25, -1.0);
    assert_eq!(a.potential(&x, 1.0), b.potential(&x, 1.0));
    assert_eq!(a.gradient(&x, 1.0), b.gradient(&x, 1.0));
    assert!(matches!(
        MetricNetwork::from_json(&json),
        Err(FormatError::Format { .. })
    ));
}
