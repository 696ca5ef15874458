;; The human does not know about the repairs, and believes the spare battery
;; was charged overnight.
(define (problem deliver-the-memo)
  (:domain mailroom)
  (:objects
    memo - letter
    desk-a - desk
    east-stairs - stairwell
    spare - battery)
  (:init
    (in-tray memo)
    (charged spare))
  (:goal (delivered memo desk-a)))
