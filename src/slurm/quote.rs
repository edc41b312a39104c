//! Shell quoting of every value that reaches a batch script, and the checks on the values that
//! become `#SBATCH` directives (which sbatch parses with rules of its own, so they are kept to
//! characters that need no quoting there).

/// `s` as one POSIX shell word: wrapped in single quotes, each `'` written as `'\''`. Nothing
/// inside single quotes is special to the shell, so `$(...)`, backquotes, `;` and spaces stay text.
pub fn sh(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// A path as one shell word (lossy for non-UTF-8 names, which are refused before this is used).
pub fn sh_path(p: &std::path::Path) -> String {
    sh(&p.to_string_lossy())
}

/// A command line whose words are each quoted, for messages and the `--dry-run` listing.
pub fn sh_line<S: AsRef<str>>(words: &[S]) -> String {
    words
        .iter()
        .map(|w| {
            let w = w.as_ref();
            if !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=:%,@+".contains(c))
            {
                w.to_string()
            } else {
                sh(w)
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A directive value (`--partition`, `--account`, ...): letters, digits and `-_.,:+@%`. A partition
/// list, an account or a QOS never needs more, and such a value means the same to sbatch and to a
/// reader of the script.
pub fn check_word(flag: &str, v: &str) -> Result<(), String> {
    if !v.is_empty()
        && v.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.,:+@%".contains(c))
    {
        Ok(())
    } else {
        Err(format!(
            "{flag} {}: use letters, digits and - _ . , : + @ % only",
            sh(v)
        ))
    }
}

/// A Slurm time limit: `MIN`, `MIN:SEC`, `H:MIN:SEC`, `D-H`, `D-H:MIN`, `D-H:MIN:SEC`, or
/// `UNLIMITED` / `INFINITE`.
pub fn check_time(v: &str) -> Result<(), String> {
    let bad = || {
        Err(format!(
            "--time {}: expected MIN, MIN:SEC, H:MIN:SEC, D-H, D-H:MIN or D-H:MIN:SEC",
            sh(v)
        ))
    };
    if v == "UNLIMITED" || v == "INFINITE" {
        return Ok(());
    }
    let (days, rest) = match v.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, v),
    };
    let numbers = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit());
    if days.is_some_and(|d| !numbers(d)) {
        return bad();
    }
    let parts: Vec<&str> = rest.split(':').collect();
    if parts.len() > 3 || !parts.iter().all(|p| numbers(p)) {
        return bad();
    }
    Ok(())
}

/// A memory size: digits, optionally followed by K, M, G or T.
pub fn check_mem(v: &str) -> Result<(), String> {
    let digits = v.trim_end_matches(['K', 'M', 'G', 'T']);
    if !digits.is_empty()
        && digits.len() + 1 >= v.len()
        && digits.chars().all(|c| c.is_ascii_digit())
    {
        Ok(())
    } else {
        Err(format!(
            "--mem {}: expected a size such as 4000, 4000M or 4G",
            sh(v)
        ))
    }
}

/// An extra `#SBATCH` line is the user's own text, written as is: it must stay one line, and it
/// must be an option (sbatch ignores the rest of a directive block after a non-option).
pub fn check_extra(v: &str) -> Result<(), String> {
    if v.chars().any(|c| c.is_control()) {
        return Err(format!(
            "--sbatch {}: one line, without control characters",
            sh(v)
        ));
    }
    if !v.trim_start().starts_with('-') {
        return Err(format!(
            "--sbatch {}: an sbatch option such as --qos=short (written after `#SBATCH `)",
            sh(v)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What `sh -c 'printf %s WORD'` prints: the shell's own reading of the quoted word.
    fn through_shell(word: &str) -> String {
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!("printf %s {word}"))
            .output()
            .unwrap();
        String::from_utf8(out.stdout).unwrap()
    }

    #[test]
    fn quoted_words_reach_the_shell_unchanged() {
        for s in [
            "plain",
            "it's",
            "''",
            "a b",
            "$(touch /nonexistent/x)",
            "`id`",
            "; rm -rf /nonexistent",
            "\"double\" and 'single'",
            "tab\tnewline\nend",
            "back\\slash",
            "",
        ] {
            assert_eq!(through_shell(&sh(s)), s, "{s:?}");
            assert_eq!(through_shell(&sh_line(&[s])), s, "{s:?}");
        }
    }

    #[test]
    fn directive_values_are_checked() {
        assert!(check_word("--partition", "debug,long").is_ok());
        assert!(check_word("--partition", "a b").is_err());
        assert!(check_word("--account", "$(x)").is_err());
        assert!(check_word("--account", "").is_err());
        for ok in [
            "30",
            "30:00",
            "1:30:00",
            "2-0",
            "2-12:00",
            "2-12:00:00",
            "UNLIMITED",
        ] {
            assert!(check_time(ok).is_ok(), "{ok}");
        }
        for bad in ["", "1h", "1:2:3:4", "-5", "1-", "1:00 ; x"] {
            assert!(check_time(bad).is_err(), "{bad}");
        }
        for ok in ["4000", "4000M", "4G"] {
            assert!(check_mem(ok).is_ok(), "{ok}");
        }
        for bad in ["", "G", "4GB", "4 G", "-1"] {
            assert!(check_mem(bad).is_err(), "{bad}");
        }
        assert!(check_extra("--qos=short").is_ok());
        assert!(check_extra("--qos=short\necho hi").is_err());
        assert!(check_extra("echo hi").is_err());
    }
}
