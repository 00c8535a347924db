//! Vector kernels of the time step shared by the integrator and its riders: the
//! Euclidean norm of the convergence tests, in eight partial sums (one running sum per
//! element waits on every addition; eight independent ones fill the vector lanes).

/// ‖v‖₂, summed in eight interleaved partial sums (a fixed order: deterministic).
pub fn norm(v: &[f64]) -> f64 {
    let split = v.len() / 8 * 8;
    let mut acc = [0.0f64; 8];
    for chunk in v[..split].chunks_exact(8) {
        for k in 0..8 {
            acc[k] += chunk[k] * chunk[k];
        }
    }
    let mut sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for x in &v[split..] {
        sum += x * x;
    }
    sum.sqrt()
}
