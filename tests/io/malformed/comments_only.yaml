# malformed: only comments, no document
# expect-key: 
# expect-line: none
# expect-message: empty case file
# nothing here
