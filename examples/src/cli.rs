//! A small argument parser: `--name value` pairs, with a usage message on any error.

/// Parsed `--name value` pairs in order.
#[derive(Debug, Clone, Default)]
pub struct Args {
    pairs: Vec<(String, String)>,
}

impl Args {
    /// Parses `--name value` (and `--name=value`); `flags` lists the names that take no value.
    pub fn parse(args: impl IntoIterator<Item = String>, flags: &[&str]) -> Result<Self, String> {
        let mut pairs = Vec::new();
        let mut it = args.into_iter();
        while let Some(a) = it.next() {
            let name = a
                .strip_prefix("--")
                .ok_or_else(|| format!("unexpected argument `{a}`"))?;
            if let Some((k, v)) = name.split_once('=') {
                pairs.push((k.to_string(), v.to_string()));
            } else if flags.contains(&name) {
                pairs.push((name.to_string(), String::new()));
            } else {
                let v = it.next().ok_or_else(|| format!("--{name} needs a value"))?;
                pairs.push((name.to_string(), v));
            }
        }
        Ok(Self { pairs })
    }
    /// Fails on names not in `known`.
    pub fn only(&self, known: &[&str]) -> Result<(), String> {
        match self
            .pairs
            .iter()
            .find(|(k, _)| !known.contains(&k.as_str()))
        {
            Some((k, _)) => Err(format!("unknown option --{k}")),
            None => Ok(()),
        }
    }
    /// The last value of `name`.
    pub fn get(&self, name: &str) -> Option<&str> {
        self.pairs
            .iter()
            .rev()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
    /// Every value of `name`, in order.
    pub fn all<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        self.pairs
            .iter()
            .filter(move |(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
    /// Whether flag `name` is present.
    pub fn flag(&self, name: &str) -> bool {
        self.pairs.iter().any(|(k, _)| k == name)
    }
    /// Parses the value of `name` or returns `default`.
    pub fn parse_or<V: std::str::FromStr>(&self, name: &str, default: V) -> Result<V, String> {
        match self.get(name) {
            None => Ok(default),
            Some(s) => s
                .parse()
                .map_err(|_| format!("--{name}: cannot parse `{s}`")),
        }
    }
}

/// Parses `B,W`, the velocity limits `|b_cmd| <= B` (m/s), `|w_cmd| <= W` (rad/s), both `> 0`.
pub fn parse_limits(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("--limits: expected B,W with B, W > 0 (m/s, rad/s), got `{s}`");
    let (b, w) = s.split_once(',').ok_or_else(bad)?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    let w: f64 = w.trim().parse().map_err(|_| bad())?;
    if b > 0.0 && w > 0.0 && b.is_finite() && w.is_finite() {
        Ok((b, w))
    } else {
        Err(bad())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_parse_and_reject() {
        assert_eq!(parse_limits("0.3,0.6"), Ok((0.3, 0.6)));
        assert_eq!(parse_limits(" 0.3 , 0.6 "), Ok((0.3, 0.6)));
        for bad in ["0.3", "0,1", "0.3,-1", "a,b", "inf,1", "0.3,0.6,1"] {
            assert!(parse_limits(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn args_parse_pairs_and_reject_unknown() {
        let a = Args::parse(
            ["--law", "9", "--gain=rho=1", "--gain", "eta=2"].map(String::from),
            &[],
        )
        .unwrap();
        assert_eq!(a.get("law"), Some("9"));
        assert_eq!(a.all("gain").collect::<Vec<_>>(), vec!["rho=1", "eta=2"]);
        assert!(a.only(&["law"]).is_err());
        assert!(Args::parse(["--law"].map(String::from), &[]).is_err());
        assert!(Args::parse(["law"].map(String::from), &[]).is_err());
    }
}
