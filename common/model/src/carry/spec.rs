//! Which channels carry which: the ship's lag-0 couplings, as gains fitted once from a
//! recording (`swellcast fit --carry`) and held fixed.
//!
//! Text form, the same for `--carry` on every command and for the pipeline's config:
//! `CHANNEL=CARRIER:GAIN[+CARRIER:GAIN…][,CHANNEL=…]`, for example
//! `yaw=roll:0.0477,def_mast=def_transverse:0.4938+roll:0.00114`. The pattern form
//! (`swellcast fit --carry`, which estimates the gains) leaves the gains out:
//! `yaw=roll,def_mast=def_transverse+roll`.

use std::fmt;

/// Most carriers one channel may have.
pub const MAX_CARRIERS: usize = 4;

/// Why a carry text or set was refused; the message names the entry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CarryError(pub String);

fn err<T>(msg: String) -> Result<T, CarryError> {
    Err(CarryError(msg))
}

/// One carried channel: its samples less Σ gain × carrier's are what its model sees.
#[derive(Debug, Clone, PartialEq)]
pub struct Carry {
    /// Index of the carried channel (in the frame's or file's channel order).
    pub channel: usize,
    /// (carrier's index, gain), at most [`MAX_CARRIERS`].
    pub carriers: Vec<(usize, f64)>,
}

/// Every carried channel of a set of channels, validated: names known, a carrier is a
/// level channel (a heading has no level to couple), no channel carries itself or is
/// carried twice, no cycle, gains finite.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CarrySet {
    carries: Vec<Carry>,
    channels: usize,
}

/// One entry of the text: the carried channel's name and its (carrier name, gain text).
type Entry<'a> = (&'a str, Vec<(&'a str, Option<&'a str>)>);

fn split_entries(text: &str) -> Result<Vec<Entry<'_>>, CarryError> {
    let mut out = Vec::new();
    for entry in text.split(',').map(str::trim).filter(|e| !e.is_empty()) {
        let Some((channel, rhs)) = entry.split_once('=') else {
            return err(format!(
                "`{entry}`: expected CHANNEL=CARRIER:GAIN[+CARRIER:GAIN…]"
            ));
        };
        let mut carriers = Vec::new();
        for term in rhs.split('+').map(str::trim) {
            let (name, gain) = match term.split_once(':') {
                Some((n, g)) => (n.trim(), Some(g.trim())),
                None => (term, None),
            };
            if name.is_empty() {
                return err(format!("`{entry}`: a carrier has no name"));
            }
            carriers.push((name, gain));
        }
        out.push((channel.trim(), carriers));
    }
    Ok(out)
}

fn index_of(names: &[String], name: &str, entry: &str) -> Result<usize, CarryError> {
    names.iter().position(|n| n == name).ok_or_else(|| {
        CarryError(format!(
            "`{entry}`: no channel `{name}` (channels: {})",
            names.join(", ")
        ))
    })
}

/// Parses the pattern form (`yaw=roll,def_mast=def_transverse+roll`): each carried
/// channel's index and its carriers' indices, validated as a [`CarrySet`] is (gains, if
/// given, are refused: this form asks for them).
pub fn parse_pattern(
    text: &str,
    names: &[String],
    circular: &[bool],
) -> Result<Vec<(usize, Vec<usize>)>, CarryError> {
    let mut carries = Vec::new();
    for (channel, terms) in split_entries(text)? {
        let entry = format!(
            "{channel}={}",
            terms.iter().map(|t| t.0).collect::<Vec<_>>().join("+")
        );
        if let Some((n, Some(g))) = terms.iter().find(|t| t.1.is_some()) {
            return err(format!(
                "`{entry}`: `{n}:{g}` gives a gain; this form names the carriers only"
            ));
        }
        let c = index_of(names, channel, &entry)?;
        let mut carriers = Vec::new();
        for (n, _) in &terms {
            carriers.push((index_of(names, n, &entry)?, 1.0));
        }
        carries.push(Carry {
            channel: c,
            carriers,
        });
    }
    let set = CarrySet::new(carries, names, circular)?;
    Ok(set
        .carries
        .iter()
        .map(|c| (c.channel, c.carriers.iter().map(|k| k.0).collect()))
        .collect())
}

impl CarrySet {
    /// No channel carried.
    pub fn none(channels: usize) -> Self {
        CarrySet {
            carries: Vec::new(),
            channels,
        }
    }

    /// Parses the text form against the channels' names (and which are headings).
    pub fn parse(text: &str, names: &[String], circular: &[bool]) -> Result<Self, CarryError> {
        let mut carries = Vec::new();
        for (channel, terms) in split_entries(text)? {
            let entry = format!(
                "{channel}={}",
                terms
                    .iter()
                    .map(|(n, g)| format!("{n}:{}", g.unwrap_or("")))
                    .collect::<Vec<_>>()
                    .join("+")
            );
            let c = index_of(names, channel, &entry)?;
            let mut carriers = Vec::new();
            for (n, g) in &terms {
                let Some(g) = g else {
                    return err(format!(
                        "`{entry}`: carrier `{n}` has no gain (CARRIER:GAIN)"
                    ));
                };
                let gain: f64 = g
                    .parse()
                    .map_err(|_| CarryError(format!("`{entry}`: gain `{g}` is not a number")))?;
                carriers.push((index_of(names, n, &entry)?, gain));
            }
            carries.push(Carry {
                channel: c,
                carriers,
            });
        }
        Self::new(carries, names, circular)
    }

    /// Validates `carries` over channels named `names`.
    pub fn new(
        carries: Vec<Carry>,
        names: &[String],
        circular: &[bool],
    ) -> Result<Self, CarryError> {
        let n = names.len();
        if circular.len() != n {
            return err(format!(
                "{} channel names but {} circular flags",
                n,
                circular.len()
            ));
        }
        let mut carried = vec![false; n];
        for c in &carries {
            let name = names.get(c.channel).map_or("?", String::as_str);
            if c.channel >= n {
                return err(format!("channel index {} of {n}", c.channel));
            }
            if carried[c.channel] {
                return err(format!("`{name}` is carried twice"));
            }
            carried[c.channel] = true;
            if c.carriers.is_empty() || c.carriers.len() > MAX_CARRIERS {
                return err(format!(
                    "`{name}` has {} carriers, need 1..={MAX_CARRIERS}",
                    c.carriers.len()
                ));
            }
            for (i, &(k, g)) in c.carriers.iter().enumerate() {
                let Some(kn) = names.get(k) else {
                    return err(format!("`{name}`: carrier index {k} of {n}"));
                };
                if k == c.channel {
                    return err(format!("`{name}` cannot carry itself"));
                }
                if circular[k] {
                    return err(format!(
                        "`{name}`: `{kn}` is a heading and cannot carry (it has no level)"
                    ));
                }
                if c.carriers[..i].iter().any(|p| p.0 == k) {
                    return err(format!("`{name}`: carrier `{kn}` named twice"));
                }
                if !g.is_finite() {
                    return err(format!("`{name}`: the gain of `{kn}` is not finite"));
                }
            }
        }
        let set = CarrySet {
            carries,
            channels: n,
        };
        if set.order().len() != n {
            return err(
                "the carries form a cycle (a channel carries, through others, itself)".into(),
            );
        }
        Ok(set)
    }

    pub fn is_empty(&self) -> bool {
        self.carries.is_empty()
    }

    pub fn channels(&self) -> usize {
        self.channels
    }

    pub fn carries(&self) -> &[Carry] {
        &self.carries
    }

    /// The carry of channel `c`, if it is carried.
    pub fn of(&self, c: usize) -> Option<&Carry> {
        self.carries.iter().find(|k| k.channel == c)
    }

    /// The channels in an order in which every carrier comes before the channels it
    /// carries (input order otherwise); shorter than the channel count if there is a
    /// cycle.
    pub fn order(&self) -> Vec<usize> {
        let n = self.channels;
        let mut done = vec![false; n];
        let mut out = Vec::with_capacity(n);
        loop {
            let before = out.len();
            for c in 0..n {
                if done[c] {
                    continue;
                }
                let ready = self
                    .of(c)
                    .is_none_or(|k| k.carriers.iter().all(|&(j, _)| done[j]));
                if ready {
                    done[c] = true;
                    out.push(c);
                }
            }
            if out.len() == n || out.len() == before {
                return out;
            }
        }
    }

    /// What channel `c`'s model sees: its sample less the carriers' (NaN if any is
    /// missing). A heading's residual is wrapped into [0, 360) like the heading.
    pub fn residual(&self, c: usize, values: &[f64], circular: bool) -> f64 {
        let z = values[c];
        let Some(k) = self.of(c) else {
            return z;
        };
        let mut r = z;
        for &(j, g) in &k.carriers {
            r -= g * values.get(j).copied().unwrap_or(f64::NAN);
        }
        if circular {
            crate::direct::unwrap::wrap_360(r)
        } else {
            r
        }
    }

    /// The text form, with every gain as given (round-trips through [`Self::parse`]).
    pub fn display<'a>(&'a self, names: &'a [String]) -> impl fmt::Display + 'a {
        struct D<'a>(&'a CarrySet, &'a [String]);
        impl fmt::Display for D<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                for (i, c) in self.0.carries.iter().enumerate() {
                    if i > 0 {
                        f.write_str(",")?;
                    }
                    write!(f, "{}=", self.1[c.channel])?;
                    for (j, (k, g)) in c.carriers.iter().enumerate() {
                        if j > 0 {
                            f.write_str("+")?;
                        }
                        write!(f, "{}:{g}", self.1[*k])?;
                    }
                }
                Ok(())
            }
        }
        D(self, names)
    }
}
