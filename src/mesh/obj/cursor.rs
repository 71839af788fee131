//! OBJ text as statements and words, read in place.
//!
//! - Words are separated by whitespace: space, tab, CR, vertical tab, form feed, and any
//!   Unicode whitespace (U+00A0 and the like, as `str::split_whitespace` has it). Other bytes,
//!   valid UTF-8 or not, belong to words.
//! - A statement ends at the end of its line, unless the line ends with `\` (then optional
//!   whitespace): the spec's line continuation, which joins the next line as if the `\` and
//!   the line break were a space.
//! - A word that starts with `#` starts a comment, which runs to the end of its line (a `\`
//!   in it continues nothing) and ends the statement. A `#` inside a word is part of it.
//! - A statement's line is the line of its first word.

/// What a byte is to the cursor.
const WORD: u8 = 0;
const SPACE: u8 = 1;
const NEWLINE: u8 = 2;
/// `\` (a continuation or part of a word) and bytes >= 0x80 (Unicode whitespace or part of a
/// word): decided by looking further.
const SPECIAL: u8 = 3;

static CLASS: [u8; 256] = {
    let mut class = [WORD; 256];
    class[b' ' as usize] = SPACE;
    class[b'\t' as usize] = SPACE;
    class[b'\r' as usize] = SPACE;
    class[0x0b] = SPACE;
    class[0x0c] = SPACE;
    class[b'\n' as usize] = NEWLINE;
    class[b'\\' as usize] = SPECIAL;
    let mut b = 0x80;
    while b < 256 {
        class[b] = SPECIAL;
        b += 1;
    }
    class
};

pub(super) struct Cursor<'a> {
    text: &'a [u8],
    at: usize,
    /// Line breaks passed so far: 0-based, the line the cursor is on.
    pub(super) newlines: u32,
}

impl<'a> Cursor<'a> {
    pub(super) fn new(text: &'a [u8]) -> Cursor<'a> {
        Cursor {
            text,
            at: 0,
            newlines: 0,
        }
    }

    /// The next statement's first word (its keyword), past blank lines and comments; None at
    /// the end of the text. The cursor's line is then the statement's.
    pub(super) fn next_statement(&mut self) -> Option<&'a [u8]> {
        loop {
            if let Some(word) = self.word() {
                return Some(word);
            }
            if self.at >= self.text.len() {
                return None;
            }
            self.end_statement();
        }
    }

    /// The next word of the current statement; None at its end (the cursor stays there).
    pub(super) fn word(&mut self) -> Option<&'a [u8]> {
        self.skip_separators();
        let text = self.text;
        match text.get(self.at) {
            None | Some(b'\n' | b'#') => return None,
            Some(_) => {}
        }
        let start = self.at;
        while let Some(&b) = text.get(self.at) {
            match CLASS[b as usize] {
                WORD => self.at += 1,
                SPECIAL if self.separator_at(self.at).is_none() => self.at += 1,
                _ => break,
            }
        }
        Some(&text[start..self.at])
    }

    /// The next word as a number, read in place; Err(None) at the statement's end, Err(word)
    /// if it is not a number.
    pub(super) fn float(&mut self) -> Result<f32, Option<&'a [u8]>> {
        self.skip_separators();
        if let Some((value, length)) = super::number::float_prefix(&self.text[self.at..])
            && self.word_ends_at(self.at + length)
        {
            self.at += length;
            return Ok(value);
        }
        Err(self.word())
    }

    /// The next word, if it is a face corner written the usual way (`v`, `v/vt`, `v//vn`,
    /// `v/vt/vn`, each index non-zero with at most 18 digits and an optional `-`): its indices,
    /// 0 where a part is empty, read in place, and the cursor moves past it. None for anything
    /// else (the statement's end included); the cursor stays before the word.
    pub(super) fn plain_corner(&mut self) -> Option<[i64; 3]> {
        self.skip_separators();
        let text = self.text;
        let mut at = self.at;
        let mut indices = [0i64; 3];
        for (part, slot) in indices.iter_mut().enumerate() {
            let negative = text.get(at) == Some(&b'-');
            at += usize::from(negative);
            let start = at;
            let mut value = 0i64;
            while let Some(&b) = text.get(at).filter(|b| b.is_ascii_digit()) {
                if at - start == 18 {
                    return None;
                }
                value = value * 10 + i64::from(b - b'0');
                at += 1;
            }
            match (at - start, value) {
                (0, _) if negative => return None,
                (0, _) => {}
                (_, 0) => return None,
                _ => *slot = if negative { -value } else { value },
            }
            if part == 2 || text.get(at) != Some(&b'/') {
                break;
            }
            at += 1;
        }
        if indices[0] == 0 || !self.word_ends_at(at) {
            return None;
        }
        self.at = at;
        Some(indices)
    }

    /// The rest of the statement as one name (`usemtl`, `mtllib`: names may hold spaces): its
    /// words and the whitespace between them as written, a line continuation read as one
    /// space. Empty if there are no more words.
    pub(super) fn name(&mut self) -> String {
        let mut name = Vec::new();
        let mut previous_end = None;
        while let Some(word) = self.word() {
            let start = self.at - word.len();
            if let Some(end) = previous_end {
                let gap = &self.text[end..start];
                if gap.contains(&b'\n') {
                    name.push(b' ');
                } else {
                    name.extend_from_slice(gap);
                }
            }
            name.extend_from_slice(word);
            previous_end = Some(self.at);
        }
        String::from_utf8_lossy(&name).into_owned()
    }

    /// Moves past the rest of the statement (its words, a comment) and the line break that
    /// ends it.
    pub(super) fn end_statement(&mut self) {
        while self.word().is_some() {}
        if self.text.get(self.at) == Some(&b'#') {
            let rest = self.text[self.at..].iter().position(|&b| b == b'\n');
            self.at = rest.map_or(self.text.len(), |i| self.at + i);
        }
        if self.at < self.text.len() {
            // At the line break.
            self.at += 1;
            self.newlines += 1;
        }
    }

    /// Moves past whitespace and line continuations.
    fn skip_separators(&mut self) {
        while let Some(&b) = self.text.get(self.at) {
            match CLASS[b as usize] {
                SPACE => self.at += 1,
                SPECIAL => match self.separator_at(self.at) {
                    Some((length, continued)) => {
                        self.at += length;
                        self.newlines += u32::from(continued);
                    }
                    None => break,
                },
                _ => break,
            }
        }
    }

    /// Whether a word may end at `at`: the text's end, whitespace, a line break or a
    /// continuation.
    fn word_ends_at(&self, at: usize) -> bool {
        match self.text.get(at) {
            None => true,
            Some(&b) => match CLASS[b as usize] {
                WORD => false,
                SPECIAL => self.separator_at(at).is_some(),
                _ => true,
            },
        }
    }

    /// At a SPECIAL byte: the length of the separator it starts, and whether it is a line
    /// continuation (which passes a line break); None if the byte belongs to a word.
    fn separator_at(&self, at: usize) -> Option<(usize, bool)> {
        let text = self.text;
        if text[at] == b'\\' {
            let mut end = at + 1;
            while end < text.len() && CLASS[text[end] as usize] == SPACE {
                end += 1;
            }
            return match text.get(end) {
                None => Some((end - at, false)),
                Some(b'\n') => Some((end + 1 - at, true)),
                Some(_) => None,
            };
        }
        let width = match text[at] {
            0xc0..=0xdf => 2,
            0xe0..=0xef => 3,
            0xf0..=0xf7 => 4,
            _ => return None,
        };
        let c = std::str::from_utf8(text.get(at..at + width)?)
            .ok()?
            .chars()
            .next()?;
        c.is_whitespace().then_some((width, false))
    }
}

/// Whether the line break at `text[newline]` ends a statement for certain: its line does not
/// end with `\` and whitespace (a `\` in a comment is no continuation, but a piece need not
/// start there).
fn ends_statement(text: &[u8], newline: usize) -> bool {
    let mut i = newline;
    while i > 0 && CLASS[text[i - 1] as usize] == SPACE {
        i -= 1;
    }
    i == 0 || text[i - 1] != b'\\'
}

/// Where a piece of `text` may end at or after `from`: just past a line break that ends a
/// statement. None if there is none.
pub(super) fn statement_boundary_after(text: &[u8], from: usize) -> Option<usize> {
    let mut at = from;
    loop {
        let newline = at + text.get(at..)?.iter().position(|&b| b == b'\n')?;
        if ends_statement(text, newline) {
            return Some(newline + 1);
        }
        at = newline + 1;
    }
}

/// The last place in `text` where a piece may end: just past its last line break that ends a
/// statement. None if there is none.
pub(super) fn last_statement_boundary(text: &[u8]) -> Option<usize> {
    let mut end = text.len();
    loop {
        let newline = text[..end].iter().rposition(|&b| b == b'\n')?;
        if ends_statement(text, newline) {
            return Some(newline + 1);
        }
        end = newline;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each statement as (line, words), read as the reader reads them.
    fn statements(text: &str) -> Vec<(u32, Vec<String>)> {
        let mut c = Cursor::new(text.as_bytes());
        let mut out = Vec::new();
        while let Some(key) = c.next_statement() {
            let line = c.newlines + 1;
            let mut words = vec![String::from_utf8_lossy(key).into_owned()];
            while let Some(w) = c.word() {
                words.push(String::from_utf8_lossy(w).into_owned());
            }
            out.push((line, words));
            c.end_statement();
        }
        out
    }

    fn s(line: u32, words: &[&str]) -> (u32, Vec<String>) {
        (line, words.iter().map(|w| w.to_string()).collect())
    }

    #[test]
    fn comments_end_any_line() {
        assert_eq!(
            statements("# header\nv 1 2 3 # c\nf 1 2 3 #note\n#\nf 1 2#3 4\n"),
            vec![
                s(2, &["v", "1", "2", "3"]),
                s(3, &["f", "1", "2", "3"]),
                s(5, &["f", "1", "2#3", "4"]),
            ]
        );
    }

    #[test]
    fn a_trailing_backslash_continues_the_statement() {
        assert_eq!(
            statements("v 1 1 0 \\\n  2\nf 1\\\n2 \\ \r\n3\nvn 1\\x 2 \\\\\n3\n"),
            vec![
                s(1, &["v", "1", "1", "0", "2"]),
                s(3, &["f", "1", "2", "3"]),
                s(6, &["vn", "1\\x", "2", "\\", "3"]),
            ]
        );
        // A continuation into a comment line ends there; a `\` in a comment continues nothing;
        // a statement's line is that of its first word; a `\` at the very end is a space.
        assert_eq!(
            statements("v 1 \\\n# c \\\n2 3\n\\\nf 1 2 3\ng x\\"),
            vec![
                s(1, &["v", "1"]),
                s(3, &["2", "3"]),
                s(5, &["f", "1", "2", "3"]),
                s(6, &["g", "x"]),
            ]
        );
    }

    #[test]
    fn whitespace_is_any_unicode_whitespace() {
        assert_eq!(
            statements("v\t1\x0b2\x0c3\r\nv 1\u{a0}2\u{3000}3 caf\u{e9}\nv\u{85}1\n"),
            vec![
                s(1, &["v", "1", "2", "3"]),
                s(2, &["v", "1", "2", "3", "caf\u{e9}"]),
                s(3, &["v", "1"]),
            ]
        );
        // Invalid UTF-8 belongs to words (shown here as U+FFFD).
        let mut c = Cursor::new(b"v 1\xa0 \xc2");
        c.next_statement();
        assert_eq!(c.word(), Some(&b"1\xa0"[..]));
        assert_eq!(c.word(), Some(&b"\xc2"[..]));
        assert_eq!(c.word(), None);
    }

    #[test]
    fn names_keep_their_inner_spaces() {
        let mut c = Cursor::new("usemtl  my   mat  # c\nmtllib a \\\n b.mtl\n".as_bytes());
        assert_eq!(c.next_statement(), Some(&b"usemtl"[..]));
        assert_eq!(c.name(), "my   mat");
        c.end_statement();
        assert_eq!(c.next_statement(), Some(&b"mtllib"[..]));
        assert_eq!(c.name(), "a b.mtl");
        c.end_statement();
        assert_eq!(c.next_statement(), None);
        assert_eq!(c.newlines, 3);
    }

    #[test]
    fn numbers_are_read_in_place_to_the_end_of_their_word() {
        let mut c = Cursor::new(b"v 1.5 -2e3\\\n.25 1.5x # 7\n");
        c.next_statement();
        assert_eq!(c.float(), Ok(1.5));
        assert_eq!(c.float(), Ok(-2000.0));
        assert_eq!(c.float(), Ok(0.25));
        assert_eq!(c.float(), Err(Some(&b"1.5x"[..])));
        assert_eq!(c.float(), Err(None));
    }

    #[test]
    fn plain_corners_are_read_in_place_and_the_rest_left_as_words() {
        let mut c =
            Cursor::new(b"f 1 -2/3 4//5 6/7/-8 9/ 1// 0 1/0 /1 -/1 1/2/3/4 2x 1\\\n\\ 3#\n");
        c.next_statement();
        for want in [
            [1, 0, 0],
            [-2, 3, 0],
            [4, 0, 5],
            [6, 7, -8],
            [9, 0, 0],
            [1, 0, 0],
        ] {
            assert_eq!(c.plain_corner(), Some(want));
        }
        // Zero, no position, a lone sign, four parts, a letter: words, for the messages.
        for word in ["0", "1/0", "/1", "-/1", "1/2/3/4", "2x"] {
            assert_eq!(c.plain_corner(), None);
            assert_eq!(c.word(), Some(word.as_bytes()));
        }
        // A continuation ends a corner, a `#` inside a word does not.
        assert_eq!(c.plain_corner(), Some([1, 0, 0]));
        assert_eq!(c.plain_corner(), None);
        assert_eq!(c.word(), Some(&b"\\"[..]));
        assert_eq!(c.plain_corner(), None);
        assert_eq!(c.word(), Some(&b"3#"[..]));
        assert_eq!(c.plain_corner(), None);
        assert_eq!(c.word(), None);
        // 18 digits at most, in place.
        let mut c = Cursor::new(b"999999999999999999 1000000000000000000");
        assert_eq!(c.plain_corner(), Some([999_999_999_999_999_999, 0, 0]));
        assert_eq!(c.plain_corner(), None);
    }

    #[test]
    fn pieces_end_only_where_statements_end() {
        let text = b"v 1 \\\n2 3\nv 4 5 6 \\ \r\nf 1\n# c \\\n";
        assert_eq!(statement_boundary_after(text, 0), Some(10));
        assert_eq!(statement_boundary_after(text, 10), Some(26));
        assert_eq!(statement_boundary_after(text, 26), None);
        assert_eq!(last_statement_boundary(text), Some(26));
        assert_eq!(last_statement_boundary(b"v 1 \\\n"), None);
    }
}
