;; The kitchen as it is (and as the human sees it): kettle and microwave both
;; work, two clean cups, the sugar bowl on the counter.
(define (problem serve-tea)
  (:domain tea)
  (:objects
    the-kettle - kettle
    the-microwave - microwave
    blue-cup red-mug - cup)
  (:init
    (works the-kettle)
    (works the-microwave)
    (clean blue-cup)
    (clean red-mug)
    (sugar-out))
  (:goal (served)))
