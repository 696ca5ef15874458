;; The robot was issued a keycard this morning, and the lights are on.
(define (problem bring-the-toner)
  (:domain stockroom)
  (:objects
    stock-door - door
    toner - item)
  (:init
    (has-keycard)
    (lights-on)
    (locked stock-door)
    (behind toner stock-door))
  (:goal (delivered toner)))
