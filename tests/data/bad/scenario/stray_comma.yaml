# problem: a stray comma (the input that hung the config reader)
,
