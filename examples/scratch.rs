use ddpp::design::*; use ddpp::linalg::*; use nalgebra::*; use ddpp::rng::Rng;
fn rm(r: &mut Rng, a: usize, b: usize) -> DMatrix<f64> { DMatrix::from_fn(a, b, |_, _| 2.0 * r.uniform() - 1.0) }
fn main() {
    let mut rng = Rng::new(5);
    let (n, m) = (3, 2);
    let a = rm(&mut rng, n, n); let b = rm(&mut rng, n, m);
    let poles = vec![C64::new(0.1,0.0), C64::new(0.2,0.0), C64::new(0.3,0.0)];
    for variant in 0..2 {
    let f0 = if variant == 0 { let f = place(&a, &b.columns(0,1).into_owned(), &poles).unwrap(); let mut f0 = DMatrix::zeros(m, n); f0.set_row(0, &f.row(0)); f0 } else { rm(&mut rng, m, n) };
    let t0 = rm(&mut rng, n, n) + DMatrix::<f64>::identity(n, n) * 2.0;
    let ad = &t0 * (&a + &b * &f0) * t0.clone().try_inverse().unwrap();
    let bd = &t0 * &b;
    // Map (T,F) -> [T A - Ad T + Bd F, T B]
    let k = n*n + m*n;
    let mut mm = DMatrix::zeros(n*n + n*m, k);
    for idx in 0..k {
        let mut t = DMatrix::zeros(n, n); let mut f = DMatrix::zeros(m, n);
        if idx < n*n { t[(idx / n, idx % n)] = 1.0 } else { let j = idx - n*n; f[(j / n, j % n)] = 1.0 }
        let r1 = &t * &a - &ad * &t + &bd * &f; let r2 = &t * &b;
        let mut col = Vec::new(); col.extend(r1.iter()); col.extend(r2.iter());
        mm.set_column(idx, &DVector::from_vec(col));
    }
    println!("variant {variant} sv {:?}", svd(&mm).unwrap().s);
    }
}
