;; The robot's map is up to date: the east stairwell was closed for repairs
;; this morning. The spare battery is flat (no `charged` atom).
(define (problem deliver-the-memo)
  (:domain mailroom)
  (:objects
    memo - letter
    desk-a - desk
    east-stairs - stairwell
    spare - battery)
  (:init
    (in-tray memo)
    (closed east-stairs))
  (:goal (delivered memo desk-a)))
